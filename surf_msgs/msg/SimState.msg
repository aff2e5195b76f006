# The full MuJoCo state of one simulator step, enough to restore it exactly and to render it.
# MuJoCo 2.2 has no mj_getState: these are the fields the project saves and restores (see surf_core tasks).
float64 time              # simulation time [s]
float64[] qpos            # generalised positions (nq)
float64[] qvel            # generalised velocities (nv)
float64[] act             # actuator activations (na)
float64[] qacc_warmstart  # solver warm start (nv); needed for bit-exact replay
