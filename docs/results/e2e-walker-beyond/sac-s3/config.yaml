# resolved configuration of this run
commit: 7fe6211
preset: fast
task: walker-walk
method: sac
seed: 3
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
