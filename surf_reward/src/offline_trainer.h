// Reward-model training from recorded data (BagDataset): k-fold held-out label accuracy, then one model
// trained on every label, its agreement with the true returns on random segment pairs, and a folder that
// reward_model_server / agent_node load (config.yaml, checkpoint/reward.ckpt) plus the figures (JSON).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bag_dataset.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/ppe_coverage.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/reward_update.h"

namespace surf_reward {

// surf: surf_update with SSL and TDA as the config says, on the recorded segments (60 steps).
// pebble: pebble_update (epochs, early stop at 97 %) on the judged window.
// supervised: surf_update with SSL and TDA off on the judged window: the labelled loss only, SURF's schedule.
// qpa: QPA's reward learning on the judged window: its crops and its iteration schedule (or PEBBLE's epochs where
// a task's qpa preset turns the schedule off, as Meta-world's), ensemble of 1; docs/beyond_surf.md.
enum class OfflineMethod { kSurf, kPebble, kSupervised, kQpa };
OfflineMethod parse_offline_method(const std::string& name);  // throws std::invalid_argument
std::string to_string(OfflineMethod method);

// The configuration to train with: the recorded one, then each "dotted.key=value" override (the experiment
// config's keys and checks; the task cannot change), then the precision (empty: keep) and the seed (none:
// keep). For `supervised` the result has method surf with ssl and tda off, so the written folder says what
// was trained. For `qpa` a run of qpa or ppe keeps its recorded values; any other run gets the method preset
// of the shipped experiment.yaml (with_method_preset) before the overrides. Throws std::invalid_argument naming a bad key or value.
surf::ExperimentConfig training_config(const surf::ExperimentConfig& recorded, OfflineMethod method,
                                       const std::vector<std::string>& overrides,
                                       const std::string& precision, std::optional<uint64_t> seed);

struct OfflineTrainerOptions {
  OfflineMethod method = OfflineMethod::kSurf;
  int folds = 5;               // k of the k-fold; 0: no cross-validation
  int agreement_pairs = 1000;  // random segment pairs for the agreement with true returns
  bool verbose = true;         // one line per training on stdout
};

struct FoldResult {
  int fold = 0;
  int train_pairs = 0, test_pairs = 0;
  int judged = 0;         // held-out FIRST / SECOND labels (EQUAL is excluded from accuracy)
  double accuracy = 0.0;  // fraction of `judged` whose predicted order matches the label
  int64_t steps = 0;      // Adam steps
  double seconds = 0.0;
};

struct OfflineReport {
  std::string method;
  int labelled_pairs = 0, equal_labels = 0, unlabelled_pairs = 0;
  std::vector<FoldResult> folds;
  double accuracy_mean = 0.0, accuracy_std = 0.0;  // over folds; std is the sample std (n - 1); NaN if < 2
  surf::reward::RewardUpdateStats final_update;    // the model trained on every label
  double final_seconds = 0.0;
  // Fraction of random pairs (cut from the rebuilt episodes, judged-window length, true sums not tied) whose
  // predicted return order matches the true one; NaN when there are no episodes.
  double agreement = 0.0;
  int agreement_pairs = 0;
  // PPE's Morse coverage net (ppe.morse only): trained after the final model on every labelled pair's steps,
  // ppe.iterations Adam steps per feedback.per_round labels (as many steps as the recording run's learner took).
  int morse_trainings = 0;
  surf::reward::MorseTrainStats morse;
  double morse_seconds = 0.0;
  double total_seconds = 0.0;
};

class OfflineTrainer {
 public:
  // `config` from training_config(). Checks that the data fits the method (segment shape, episodes for SSL).
  OfflineTrainer(const BagDataset& data, surf::ExperimentConfig config, OfflineTrainerOptions options);
  ~OfflineTrainer();

  // The k-fold evaluation, then the final model on every label and its agreement with true returns.
  OfflineReport run();
  // The final model (after run()).
  surf::reward::RewardEnsemble& model();
  const surf::ExperimentConfig& config() const { return config_; }

  // Throws unless `dir` is absent or an empty folder (a run's or an earlier output is never overwritten).
  static void check_output_folder(const std::string& dir);
  // DIR/config.yaml (loadable with surf::load_resolved_config), DIR/checkpoint/reward.ckpt (and morse.ckpt with
  // ppe.morse), DIR/train_offline.json.
  void write(const std::string& dir, const OfflineReport& report, const std::vector<std::string>& bags) const;

 private:
  // A fresh ensemble from `seed`, trained on the pairs at `indices`; returns the update's figures.
  surf::reward::RewardUpdateStats train(surf::reward::RewardEnsemble& ensemble,
                                        const std::vector<int>& indices, uint64_t seed) const;
  std::unique_ptr<surf::reward::RewardEnsemble> new_ensemble(uint64_t seed) const;
  // ppe.morse: PPE's coverage net on every labelled pair (its stream from `seed`), into coverage_ and `report`.
  void train_coverage(OfflineReport& report, uint64_t seed);

  const BagDataset& data_;
  const surf::ExperimentConfig config_;
  const OfflineTrainerOptions options_;
  surf::reward::SegmentPairs
      training_pairs_;                       // what the method trains on (recorded or judged-window segments)
  surf::reward::SegmentPairs judged_pairs_;  // the judged window of every pair (evaluation)
  std::vector<int> labels_;                  // y: 0, 1 or -1
  std::unique_ptr<surf::reward::PairStore> unlabelled_;
  std::unique_ptr<surf::reward::RewardEnsemble> final_;
  std::unique_ptr<surf::PpeCoverage> coverage_;  // ppe.morse: the final Morse net
};

// Fraction of pairs with label 0 / 1 whose predicted window-return order matches (a predicted tie counts as
// "first", as argmax); `judged` gets how many were counted. Pairs labelled -1 (EQUAL) are skipped.
double label_accuracy(surf::reward::RewardEnsemble& ensemble, const surf::reward::SegmentPairs& pairs,
                      const std::vector<int>& labels, int& judged);

}  // namespace surf_reward
