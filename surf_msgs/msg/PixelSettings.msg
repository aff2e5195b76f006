# How a simulator node makes a pixel run's observation frames (observation = pixels; docs/pixels.md). The agent
# sends them with every EnvResetPixels / EnvStepPixels call, so a respawned sim_node needs no set-up.
uint32 size              # frame side [px] (square frames; DrQ-v2: 84)
uint32 action_repeat     # control steps per agent step, the same action held (DrQ-v2: 2)
string camera            # camera of the task model (the agent resolves the task's pixel camera: walker and
                         #   cheetah `side`, quadruped `y`)
bool fast                # the renderer's fast look (no shadows, reflections, skybox, MSAA): pixel runs use true
