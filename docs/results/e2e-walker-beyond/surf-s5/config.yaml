# resolved configuration of this run
commit: faf2aae
preset: fast
task: walker-walk
method: surf
seed: 5
steps: 500000
precision: auto
results_dir: results
schedule:
  seed_steps: 1000
  unsup_steps: 9000
  eval_every: 10000
  eval_episodes: 10
  checkpoint_every: 20000
feedback:
  budget: 100
  per_round: 10
  interval: 20000
  sampler: disagreement
  oversampling: 10
  pool: 100
  segment: 50
  teacher: oracle
  teacher_threshold_quirk: true
sac:
  hidden: [256, 256]
  batch: 512
  lr: 0.00050000000000000001
  alpha_lr: 0.0001
  init_temperature: 0.10000000000000001
  discount: 0.98999999999999999
  tau: 0.0050000000000000001
  target_update_every: 2
  log_std_bounds: [-5, 2]
reward:
  ensemble: 3
  hidden: [256, 256, 256]
  lr: 0.00029999999999999997
  batch: 128
  pebble_epochs: 50
  surf_update: 1000
  entropy_k: 5
  entropy_std_quirk: true
  label_margin: 0
surf:
  ssl: true
  tda: true
  threshold: 0.98999999999999999
  mu: 4
  lambda: 1
  unlabelled_ratio: 100
  window: 5
  crop: 5
  augmentation: none
qpa:
  augmentation: false
  crops: 20
  schedule: false
  update: 2000
  stop_accuracy: 0.97999999999999998
  hybrid_replay: false
  omega: 0.5
rune:
  bonus: false
  beta0: 0.050000000000000003
  decay: 1.0000000000000001e-05
ppe:
  morse: false
  iterations: 200
  lambda: 5
  uniform_actions: 10
  batch: 256
  lr: 0.00029999999999999997
  hidden: [256, 256, 256]
  ext: false
  ext_after_budget: true
  epsilon: 0.01
  mdq: false
  kappa: 0.5
  candidates: 10
  mdq_pool: false
observation: states
pixels:
  size: 84
  action_repeat: 2
  frame_stack: 3
  camera: ""
  filters: 32
  feature_dim: 50
  hidden: 1024
  lr: 0.0001
  batch: 256
  n_step: 3
  discount: 0.98999999999999999
  tau: 0.01
  update_every: 2
  shift_pad: 4
  std_init: 1
  std_final: 0.10000000000000001
  std_duration: 500000
  stddev_clip: 0.29999999999999999
  replay_capacity: 1000000
  labelled_capacity: 2000
  unlabelled_capacity: 10000
  reward_pass_pairs: 1
  reward_precision: fp32
