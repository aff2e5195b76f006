// The one translation from a run's ExperimentConfig (the resolved yaml) to the configurations of the algorithms it
// drives. Every user - the in-process experiment, the reward node, the offline trainer, the benches and the
// tests - goes through these functions, so a setting means the same everywhere and is read in one place.
#pragma once

#include "surf/common/segment_geometry.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/reward_update.h"
#include "surf/rl/sac_config.h"
#include "surf/teacher/scripted_teacher.h"

namespace surf {

// feedback.segment judged steps; SURF stores surf.window more on each side, PEBBLE none.
SegmentGeometry segment_geometry(const ExperimentConfig& config);

// SAC's networks, optimisers and target update (spec §7.1).
rl::SacConfig sac_config(const ExperimentConfig& config, int obs_dim, int action_dim);

// The reward ensemble's architecture and optimiser (spec §2), for learners and their remote copies.
reward::RewardEnsembleConfig reward_ensemble_config(const ExperimentConfig& config, int obs_dim, int action_dim);

// The scripted teacher of feedback.teacher (B-Pref preset, threshold quirk) judging segments of `segment`.
teacher::TeacherConfig teacher_config(const ExperimentConfig& config, const SegmentGeometry& segment,
                                      int episode_length);

// QPA's crops (qpa.crops per pair) inside the labelled window of stored segments of `segment`.
reward::QpaCropConfig qpa_crop_config(const ExperimentConfig& config, const SegmentGeometry& segment);

// Which reward update a round runs: the iteration walk (surf_update: SURF, or any method with qpa.schedule) or
// PEBBLE's epochs (pebble_update).
bool uses_iteration_walk(const ExperimentConfig& config);

// PEBBLE's round of epochs with early stop (spec §2.1); QPA's crops when qpa.augmentation.
reward::PebbleUpdateConfig pebble_update_config(const ExperimentConfig& config, const SegmentGeometry& segment);
// The same on segment_geometry(config).
reward::PebbleUpdateConfig pebble_update_config(const ExperimentConfig& config);

// The iteration walk on stored segments of `segment`. SURF (spec §2.2, §5): pseudo-labels when surf.ssl (the
// caller also turns them off when it has no unlabelled pair), crops of feedback.segment +- surf.crop. With
// qpa.schedule: qpa.update steps per label and QPA's early stop; qpa.augmentation: QPA's crops instead of TDA.
// For a PEBBLE-based method (no SURF): no pseudo-labels and no TDA.
reward::SurfUpdateConfig surf_update_config(const ExperimentConfig& config, const SegmentGeometry& segment);

}  // namespace surf
