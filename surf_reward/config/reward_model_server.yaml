# Parameters of surf_reward/reward_model_server (private namespace ~). This file is the only source of defaults.
run_folder: ""        # run folder to load at start (config.yaml + checkpoint/reward.ckpt); "" = wait for ~load
