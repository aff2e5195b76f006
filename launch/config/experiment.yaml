# The single source of defaults of an experiment (in-process runner `scripts/run` and `roslaunch launch/experiment.launch`).
# Values are the paper's / reference code's (spec: SURF + PEBBLE on B-Pref), unless a comment says otherwise.
# Resolution order: this `defaults` block -> `methods.<method>` (method presets, e.g. qpa) -> `tasks.<task>` ->
# `tasks.<task>.methods.<method>` (a preset refined for one task, e.g. QPA's Meta-world path) ->
# `observations.<observation>` (pixels only) and its `tasks.<task>` -> `presets.<preset>` -> command-line / launch
# arguments.
# Units: steps are environment (control) steps (pixel runs: agent steps of 2 control steps, see `pixels`);
# learning rates per Adam step.

default_preset: fast         # the preset of a run that names none (scripts/run, scripts/experiment, roslaunch)

defaults:
  task: walker-walk          # walker-stand|walker-walk|walker-run|cheetah-run|quadruped-walk|quadruped-run|mw-<name>
  method: surf               # sac (true reward) | pebble | surf | qpa | ppe (= pebble + the values of methods.<name> below)
  seed: 12345                # the B-Pref / SURF README seed
  steps: 500000              # total environment steps (num_train_steps)
  precision: auto            # auto (bf16 where the CPU has it, else fp32) | fp32 | bf16, for every network
  results_dir: results       # run folders go to <results_dir>/<task>-<method>-s<seed>-<time>
  observation: states        # states | pixels: DrQ-v2 from 84x84 renders, methods sac / pebble / surf (observations.pixels; docs/pixels.md)

  schedule:
    seed_steps: 1000         # uniform random actions before learning (num_seed_steps)
    unsup_steps: 9000        # PEBBLE state-entropy pre-training steps after the seed steps (num_unsup_steps)
    eval_every: 10000        # evaluate every N steps (eval_frequency)
    eval_episodes: 10        # deterministic episodes (action = tanh(mean)) per evaluation
    checkpoint_every: 20000  # full checkpoint every N steps for --resume (0: only at the end); docs/loop.md

  feedback:
    budget: 100              # max_feedback: total queries asked over the run
    per_round: 10            # reward_batch: queries per feedback round (M); the last round is truncated to the budget
    interval: 20000          # num_interact: steps between feedback rounds (first round at seed_steps + unsup_steps)
    sampler: disagreement    # uniform|disagreement|entropy|kcenter|kcenter_disagreement|kcenter_entropy|gap (first round: uniform; gap, ours: largest predicted return difference)
    oversampling: 10         # large_batch: candidates per query for the non-uniform samplers
    pool: 100                # query pool: the last N complete episodes (max_reward_buffer_size; QPA: 10 on DMC)
    segment: 50              # steps the teacher judges (size_segment)
    teacher: oracle          # oracle|noisy|myopic|mistake|skip|equal (B-Pref presets)
    teacher_threshold_quirk: true  # reference: skip/equal thresholds use margin*eps^2 after the first round

  sac:
    hidden: [1024, 1024]     # actor and critic hidden layers (DMControl)
    batch: 1024
    lr: 5.0e-4               # actor_lr = critic_lr (walker, cheetah)
    alpha_lr: 1.0e-4
    init_temperature: 0.1
    discount: 0.99
    tau: 0.005               # Polyak rate of the target critic
    target_update_every: 2   # steps
    log_std_bounds: [-5, 2]

  reward:
    ensemble: 3
    hidden: [256, 256, 256]  # LeakyReLU(0.01), tanh output
    lr: 3.0e-4
    batch: 128               # labelled pairs per Adam step
    pebble_epochs: 50        # PEBBLE reward_update: epochs per round, early stop at 97 % train accuracy
    surf_update: 1000        # SURF reward_update: ceil(surf_update * labelled / 128) Adam steps per round
    entropy_k: 5             # PEBBLE state-entropy k-NN (topK)
    entropy_std_quirk: true  # reference's running-mean bug in the intrinsic-reward normalisation
    label_margin: 0.0        # soft-label margin m: targets one-hot*(1-2m)+m (reference label_margin, default 0)
    skip_zero_gradient_rows: false  # speed, ours: SURF's update (and QPA's schedule) back-propagates only the
                             # steps with a nonzero gradient (inside a crop, of a confident pair); same maths, other
                             # summation order, so other bits: off keeps runs byte-identical (docs/reward.md)

  surf:
    ssl: true                # semi-supervised pseudo-labels
    tda: true                # temporal cropping
    threshold: 0.99          # tau, pseudo-label confidence (paper; code default 0.95)
    mu: 4                    # unlabelled batch = mu * 128 (paper; code default 1)
    lambda: 1.0              # weight of the unlabelled loss
    unlabelled_ratio: 100    # inv_label_ratio: unlabelled pairs per query (paper: 100 for budgets < 1000, else 10)
    window: 5                # dataaug_window: segment = segment + 2*window = 60
    crop: 5                  # crop_range: cropped length in [segment - crop, segment + crop]
    augmentation: none       # none | ras (amplitude U[0.8,1.2]) | gaussian (state noise), the paper's ablations

  # Beyond SURF (docs/beyond_surf.md): each component is off by default and composes with pebble and surf.
  qpa:                       # QPA, Hu et al. ICLR 2024 (huxiao09/QPA); its query pool is feedback.pool
    augmentation: false      # labelled loss over `crops` crops per pair (length U{H-15..H-5}); excludes surf.tda
    crops: 20                # data_aug_ratio
    schedule: false          # ceil(update * N_labelled / reward.batch) steps per round, stop at running accuracy
    update: 2000             # reward_update of the schedule (DMC)
    stop_accuracy: 0.98      # early stop: running training accuracy of the round >= this (0: none, all steps run)
    hybrid_replay: false     # while feedback < budget: floor(B(1-omega)) uniform + floor(B omega) of the last n episodes
    omega: 0.5               # her_ratio; n = min(feedback.pool, complete episodes)
  rune:                      # RUNE, Liang et al. ICLR 2022 (rll-research/rune)
    bonus: false             # critic target + beta_t * population std of the members' r_hat (reward.ensemble >= 2)
    beta0: 0.05              # beta_0
    decay: 1.0e-5            # rho: beta_t = beta0 * (1 - rho)^t, t = global environment step
  ppe:                       # PPE, Zhu et al. NeurIPS 2025 (docs/ppe.md); ext and mdq need morse
    morse: false             # train the Morse coverage net after each reward update, on the labelled pairs' steps
    iterations: 200          # its Adam steps per round (App. F.2)
    lambda: 5.0              # RBF kernel scale (Tab. 11)
    uniform_actions: 10      # uniform actions per labelled state in the loss's negative term (our choice)
    batch: 256               # labelled steps per Adam step (our choice)
    lr: 3.0e-4               # Adam (our choice, the reward model's)
    hidden: [256, 256, 256]  # ReLU layers (Tab. 11)
    ext: false               # data collection with EXT (actor's Gaussian moved up dM/da) once the Morse net is trained
    ext_after_budget: true   # EXT to the run's end; false: the actor's own samples once the budget is spent (the
                             #   paper does not say which: docs/ppe.md)
    epsilon: 0.01            # EXT's KL bound to the actor (Tab. 11)
    mdq: false               # mixture-distribution queries from the second round on (the first keeps the sampler)
    kappa: 0.5               # share of pairs from uncovered segments (Tab. 11)
    candidates: 10           # uniform candidate pairs per query that MDQ filters (QPA's draw)
    mdq_pool: false          # true: MDQ draws from every segment of the pool D_cp, scored from D_m (Alg. 2 as
                             #   written); false: it filters the candidates above (§3.2's post-filter; docs/ppe.md §4)

  # DrQ-v2 from pixels (spec/pixels.md §1-3: D = facebookresearch/drqv2 c0c650b, its cfgs/config.yaml and
  # cfgs/task/*.yaml). Read only when observation = pixels; then `steps` and `schedule` count AGENT steps: one
  # agent step = action_repeat control steps and one render, so frames (DrQ-v2's unit) = action_repeat x steps.
  pixels:
    size: 84                 # frame side (D dmc.py: 84x84 RGB)
    action_repeat: 2         # control steps per agent step, rewards summed (D cfgs/config.yaml)
    frame_stack: 3           # frames on the channel axis, oldest first (D)
    camera: ""               # empty: the task's (walker, cheetah "side" = camera_id 0; quadruped "y" = camera_id 2)
    filters: 32              # encoder: 4 convs 3x3, 32 channels, strides 2,1,1,1 (D drqv2.py Encoder)
    feature_dim: 50          # trunk Linear -> LayerNorm -> tanh width (D)
    hidden: 1024             # actor / critic MLP width (D)
    lr: 1.0e-4               # the three Adams (D)
    batch: 256               # D cfgs/task medium (cheetah, quadruped); walker 512 (observations.pixels.tasks)
    n_step: 3                # n-step returns (D medium); walker 1
    discount: 0.99           # gamma (D)
    tau: 0.01                # Polyak rate of the target critic (D critic_target_tau)
    update_every: 2          # agent steps between updates (D update_every_steps)
    shift_pad: 4             # random shift: replicate pad 4, integer crop (D RandomShiftsAug)
    std_init: 1.0            # exploration std linear(1.0, 0.1, N) over agent steps (D stddev_schedule)
    std_final: 0.1
    std_duration: 500000     # N: D medium.yaml 500k; walker (easy.yaml) 100k
    stddev_clip: 0.3         # noise clip of the target and actor samples (D)
    replay_capacity: 1000000 # transitions (D replay_buffer_size); ~21.2 kB per agent step at 84x84 (docs/pixels.md)
    labelled_capacity: 2000  # method surf: labelled pairs kept, the oldest dropped beyond (S: capacity 2000, spec §6)
    unlabelled_capacity: 10000  # method surf: unlabelled pairs kept (S: 2000 x inv_label_ratio 5, spec §6)
    reward_pass_pairs: 1     # methods pebble / surf / qpa: segment pairs per forward + backward pass of the pixel
                             # reward model. Memory, not maths: the loss is the same sum in passes (rounding
                             # differs). Measured at 16 + 16 pairs of 54 steps: 1 pair 1.8 GB peak, 4 pairs 5.2 GB,
                             # same speed; all 32 at once (S's one PyTorch pass) did not fit in 24 GB (docs/pixels.md)
    reward_precision: fp32   # the pixel reward model's products: fp32 (S) | bf16 (OURS, not the reference: needs
                             # AVX512-BF16; fp32 parameters and Adam as the bf16 agent; speed in docs/pixels.md).
                             # Independent of `precision`, which sets the agent's

# Method presets: `method: <name>` applies these values on the defaults (before the task, preset and overrides).
# qpa and ppe run PEBBLE's reward learning (segments of feedback.segment steps); a preset named surf_<name> runs
# SURF's, pebble_<name> PEBBLE's (the name says the learner, so a run's config.yaml does too). Any combination is
# also `method: surf` with the options set (e.g. --set feedback.pool=10 --set qpa.hybrid_replay=true).
methods:
  qpa:                       # QPA on PEBBLE [QPA-code run_QPA.sh, DMC]; SAC settings: the task's (see docs)
    feedback: {pool: 10, sampler: uniform}
    reward: {ensemble: 1}
    qpa: {augmentation: true, schedule: true, hybrid_replay: true, omega: 0.5}
  ppe:                       # "PPE" of the paper = QPA + its three components (PPE §4)
    feedback: {pool: 10, sampler: uniform}
    reward: {ensemble: 1}
    qpa: {augmentation: true, schedule: true, hybrid_replay: true, omega: 0.5}
    ppe: {morse: true, ext: true, mdq: true}
  # QPA and PPE without the reward rounds' early stop (OURS, issue 18 item 5; docs/beyond_surf.md "Without the
  # early stop"): each round runs all its ceil(qpa.update * N / reward.batch) steps. PEBBLE's learner, as qpa / ppe.
  pebble_qpa_nostop:
    feedback: {pool: 10, sampler: uniform}
    reward: {ensemble: 1}
    qpa: {augmentation: true, schedule: true, hybrid_replay: true, omega: 0.5, stop_accuracy: 0}
  pebble_ppe_nostop:
    feedback: {pool: 10, sampler: uniform}
    reward: {ensemble: 1}
    qpa: {augmentation: true, schedule: true, hybrid_replay: true, omega: 0.5, stop_accuracy: 0}
    ppe: {morse: true, ext: true, mdq: true}
  # QPA asking the pairs its reward model tells apart most clearly (OURS, issue 18 item 5; docs/beyond_surf.md
  # "Queries with larger gaps"): feedback.sampler gap from the second round on. PEBBLE's learner, as qpa.
  pebble_qpa_gap:
    feedback: {pool: 10, sampler: gap}
    reward: {ensemble: 1}
    qpa: {augmentation: true, schedule: true, hybrid_replay: true, omega: 0.5}
  # SURF combinations (OURS, docs/beyond_surf.md "SURF combinations"): a preset named surf_<name> runs SURF's reward
  # learning (pseudo-labels, temporal crops, its ensemble and update count) with the options below; pebble_<name>
  # would run PEBBLE's. QPA's augmentation is not among them: it crops as SURF's TDA does (refused together).
  surf_qpa:                  # SURF + QPA's policy-aligned query pool (the last 10 episodes, uniform) and hybrid replay
    feedback: {pool: 10, sampler: uniform}
    qpa: {hybrid_replay: true, omega: 0.5}
  surf_ppe:                  # surf_qpa + PPE's Morse coverage net, EXT behaviour policy and MDQ queries
    feedback: {pool: 10, sampler: uniform}
    qpa: {hybrid_replay: true, omega: 0.5}
    ppe: {morse: true, ext: true, mdq: true}

# observation = pixels applies this after the task section (before presets and overrides): DrQ-v2's schedule in
# agent steps (spec/pixels.md §1-2: D trains on 1M frames in SURF's pixel runs; seeding 4000 frames; evaluation
# every 10,000 frames over 10 episodes), then `tasks.<task>` for the per-task values of D's cfgs/task/*.yaml.
observations:
  pixels:
    steps: 500000            # agent steps = 1M frames (SURF's pixel runs; D itself trains 1.1M / 3.1M frames)
    schedule:
      seed_steps: 2000       # uniform actions (num_expl_steps) and no update before this step (num_seed_frames/2)
      unsup_steps: 0         # SURF's pixel runs use no unsupervised pre-training
      eval_every: 5000       # 10,000 frames
      eval_episodes: 10
      checkpoint_every: 10000  # our choice: a checkpoint of a full replay is ~10 GB at 500k steps
    # method pebble from pixels (S pixel_train_PEBBLE.py; spec §5-7): the perfect teacher (through the graph
    # also a human or outside teacher: launch teacher:=human|external, docs/pixels.md), uniform queries among
    # the latest 20 episodes (reward_max_episodes), sessions as the paper's walker runs (200 queries, 10 per
    # session, every 30,000 frames = 15,000 agent steps, the first at 4,000 frames = seed_steps).
    feedback: {budget: 200, per_round: 10, interval: 15000, sampler: uniform, pool: 20}
    reward:
      lr: 1.0e-4             # PEBBLE-pixel's default (SURF-pixel's README runs use 3e-5)
      batch: 16              # pairs per Adam step
      hidden: [256, 256]     # Linear(256) ReLU Linear(256) ReLU Linear(1) tanh after each member's conv encoder
      pebble_epochs: 200     # reward_update: passes over the labels, early stop above 97 % train accuracy
    # method surf from pixels (S pixel_train_PEBBLE_semi.py and its README commands; spec/pixels.md §5-7): the same
    # sessions, queries and teacher as pebble above, then these (applied before tasks.<task> below). They replace
    # the state SURF values of `defaults.surf` / `tasks`, whose sources differ.
    methods:
      surf:
        reward:
          lr: 3.0e-5         # S README reward_lr (all three tasks)
          surf_update: 20    # S reward_update: 20 x ceil(min(labelled, labelled_capacity) / reward.batch) iterations
                             #   per session, each one Adam step per member (NOT the state formula ceil(20 N / B))
        surf:
          ssl: true          # the pseudo-labelled unlabelled term (S semi_train_reward)
          tda: true          # temporal crops of labelled and unlabelled pairs (S get_cropping_mask)
          threshold: 0.99    # tau, pseudo-labels kept at max probability >= tau (S README, T pixel table)
          mu: 1              # unlabelled pairs per labelled pair in a minibatch: 16 x 1 (S README, T)
          lambda: 0.1        # unlabelled loss weight: walker, quadruped (S README, T); cheetah 1 (tasks below)
          unlabelled_ratio: 5  # inv_label_ratio: new unlabelled pairs per query of a session (S README)
          window: 2          # w = time_shift: segments of 50 + 2w = 54 steps (S README walker / quadruped, T)
          crop: 2            # c = time_crop: crop lengths U{50-c .. 50+c} = [48, 52] (S README, T)
          augmentation: none # S img_shift 0: no image augmentation in reward learning
      # method qpa from pixels: QPA's options on PEBBLE-pixel (OUR composition: QPA published no pixel runs). From
      # methods.qpa and QPA's DMC values: the pool of the last 10 episodes (its uniform queries come from them), one
      # member, 20 crops of H-15 .. H-5 steps per labelled pair, the hybrid replay (omega 0.5, the last 10
      # episodes) while feedback remains. PEBBLE-pixel's passes stand in for QPA's schedule (docs/pixels.md).
      qpa:
        feedback: {pool: 10}
        reward: {ensemble: 1}
        qpa: {augmentation: true, crops: 20, schedule: false, hybrid_replay: true, omega: 0.5}
    tasks:
      walker-walk: {pixels: {batch: 512, n_step: 1, std_duration: 100000}}   # D walker_walk.yaml, easy.yaml
      walker-stand: {pixels: {batch: 512, n_step: 1, std_duration: 100000}}  # as walker-walk (D easy.yaml)
      walker-run: {pixels: {batch: 512, n_step: 1}}  # spec gives "walker" batch/n-step; N 500k (medium) ASSUMED
      cheetah-run:           # spec §7: every 20k frames; method surf: lambda 1, w = c = 5 (S README, T pixel table)
        feedback: {budget: 1000, per_round: 25, interval: 10000}
        surf: {lambda: 1.0, window: 5, crop: 5}
      quadruped-walk: {feedback: {budget: 1000, per_round: 50, interval: 15000}}  # spec §7: every 30k frames
      quadruped-run: {feedback: {budget: 1000, per_round: 50, interval: 15000}}   # as quadruped-walk (ASSUMED)

# Per-task settings (paper Table 1, SURF/B-Pref READMEs). The SURF README gives reward_update (surf_update) and
# inv_label_ratio (unlabelled_ratio) for Walker (1000, 100) and Hammer (20, 10) only: cheetah and quadruped take
# walker's surf_update 1000 (EXTRAPOLATED, no published value), and their unlabelled_ratio follows the paper's rule
# (100 x labels for budgets < 1000, else 10 x: cheetah 100 (inherited), quadruped 10).
tasks:
  walker-walk: {}
  walker-stand: {}
  walker-run: {}
  cheetah-run:
    steps: 1000000
    surf: {threshold: 0.999}  # surf_update 1000 and unlabelled_ratio 100 inherited: extrapolated (see above)
  quadruped-walk:
    steps: 1000000
    sac: {lr: 1.0e-4}
    feedback: {budget: 1000, per_round: 100, interval: 30000}
    surf: {unlabelled_ratio: 10}  # the paper's rule for budget >= 1000; surf_update 1000 extrapolated
  quadruped-run:
    steps: 1000000
    sac: {lr: 1.0e-4}
    feedback: {budget: 1000, per_round: 100, interval: 30000}
    surf: {unlabelled_ratio: 10}  # as quadruped-walk
  # Meta-world v2 (docs/tasks.md). Common to all six (SURF config/agent/sac_metaworld.yaml, its README Hammer
  # command and paper App. C; spec/metaworld-figures.md §1): SAC 3 x 256, batch 512, lr 3e-4; a feedback round
  # every 5000 steps (num_interact); mu 4, lambda 1 (the defaults); tau 0.999 for window-open and sweep-into,
  # else 0.99; unlabelled pairs 10 per query for budgets >= 1000, else 100 (the paper's rule). Queries and steps
  # per task: the re-run of the official code in PPE (NeurIPS 2025), appendix table. Queries per round: the
  # paper's pairs 10000/50, 4000/20, 2000/25, 400/10; door-open's 3000 has no stated pair, 25 is our choice.
  # Evaluation every 10k steps over 10 episodes (the defaults) writes the success rate in % to eval.csv.
  # Reward updates: the only published Meta-world values are the Hammer commands' (B-Pref/SURF READMEs): PEBBLE
  # reward_update 10 epochs, SURF reward_update 20 (ceil(20 * labelled / 128) steps per round). The other five tasks
  # take Hammer's values (EXTRAPOLATED, as the README commands are the only source); DMC's 50 / 1000 would make
  # SURF's window-open rounds ~50x longer than the reference's.
  mw-window-open:
    steps: 500000
    sac: {hidden: [256, 256, 256], batch: 512, lr: 3.0e-4}
    reward: {pebble_epochs: 10, surf_update: 20}
    feedback: {budget: 400, per_round: 10, interval: 5000}
    surf: {threshold: 0.999, unlabelled_ratio: 100}
    # tasks.<task>.methods refines a method preset on this task, after the task's values. QPA's Meta-world reward
    # path [QPA-code train_reward, run_QPA.sh]: PEBBLE epochs (up to 200, stop at 0.97 mean accuracy), no crops, no
    # iteration schedule; a pool of 30 episodes (run_QPA.sh: drawer-open 30, door-open 60; the other four tasks
    # have no published value: 30 is our choice). SAC keeps the task's 3x256 (QPA ran 2x1024: docs/beyond_surf.md).
    methods: &qpa_metaworld_30
      qpa: &qpa_metaworld_pool_30
        feedback: {pool: 30}
        reward: {pebble_epochs: 200}
        qpa: {augmentation: false, schedule: false}
      ppe: *qpa_metaworld_pool_30  # PPE runs on QPA's path
  mw-door-open:
    steps: 1000000
    sac: {hidden: [256, 256, 256], batch: 512, lr: 3.0e-4}
    reward: {pebble_epochs: 10, surf_update: 20}
    feedback: {budget: 3000, per_round: 25, interval: 5000}
    surf: {threshold: 0.99, unlabelled_ratio: 10}
    methods:                 # QPA's Meta-world path (see mw-window-open) with run_QPA.sh's door-open pool of 60
      qpa: &qpa_metaworld_pool_60
        feedback: {pool: 60}
        reward: {pebble_epochs: 200}
        qpa: {augmentation: false, schedule: false}
      ppe: *qpa_metaworld_pool_60
  mw-button-press:
    steps: 1000000
    sac: {hidden: [256, 256, 256], batch: 512, lr: 3.0e-4}
    reward: {pebble_epochs: 10, surf_update: 20}
    feedback: {budget: 2000, per_round: 25, interval: 5000}
    surf: {threshold: 0.99, unlabelled_ratio: 10}
    methods: *qpa_metaworld_30
  mw-drawer-open:
    steps: 1000000
    sac: {hidden: [256, 256, 256], batch: 512, lr: 3.0e-4}
    reward: {pebble_epochs: 10, surf_update: 20}
    feedback: {budget: 4000, per_round: 20, interval: 5000}
    surf: {threshold: 0.99, unlabelled_ratio: 10}
    methods: *qpa_metaworld_30
  mw-sweep-into:
    steps: 2000000
    sac: {hidden: [256, 256, 256], batch: 512, lr: 3.0e-4}
    reward: {pebble_epochs: 10, surf_update: 20}
    feedback: {budget: 10000, per_round: 50, interval: 5000}
    surf: {threshold: 0.999, unlabelled_ratio: 10}
    methods: *qpa_metaworld_30
  mw-hammer:
    steps: 2000000
    sac: {hidden: [256, 256, 256], batch: 512, lr: 3.0e-4}
    reward: {pebble_epochs: 10, surf_update: 20}
    feedback: {budget: 10000, per_round: 50, interval: 5000}
    surf: {threshold: 0.99, unlabelled_ratio: 10}
    methods: *qpa_metaworld_30

# Presets change scale, not protocol.
presets:
  paper: {}                  # exactly the values above: hours to days per seed on 2 CPU cores
  fast:                      # same protocol, smaller SAC: a 500k-step walker run in well under a few hours here
    sac: {hidden: [256, 256], batch: 512}
  smoke:                     # a few thousand steps, for tests: every phase runs at least once
    steps: 3000
    sac: {hidden: [64, 64], batch: 64}
    reward: {hidden: [64, 64, 64], pebble_epochs: 5, surf_update: 20}
    qpa: {update: 40}
    ppe: {iterations: 20, batch: 64, hidden: [64, 64]}
    schedule: {seed_steps: 200, unsup_steps: 800, eval_every: 1000, eval_episodes: 1, checkpoint_every: 0}
    feedback: {budget: 20, per_round: 10, interval: 1000}
    surf: {unlabelled_ratio: 10}
