# The full MuJoCo state of one simulator step: restoring it and applying the same actions reproduces the
# trajectory bit for bit, and it is all a renderer needs. MuJoCo 2.2 has no mj_getState; these are the fields
# surf_core's SimState saves (see src/include/surf/tasks/task.h).
string task               # the task the state belongs to, e.g. walker-walk
float64 time              # simulation time [s]
float64[] qpos            # generalised positions (nq)
float64[] qvel            # generalised velocities (nv)
float64[] act             # actuator activations (na)
float64[] ctrl            # controls applied (nu)
float64[] qacc_warmstart  # constraint solver warm start (nv)
float64[] qfrc_applied    # user-applied generalised forces (nv)
float64[] xfrc_applied    # user-applied Cartesian forces (6 per body)
float64[] mocap_pos
float64[] mocap_quat
float64[] userdata
float64[] sensordata      # so acceleration-stage sensors read as before the save
uint32 episode_step       # control steps taken in the episode when saved
bool episode_over         # the episode had ended when saved
