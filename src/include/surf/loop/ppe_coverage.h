// The learner side of PPE (docs/ppe.md §6 hooks 1 and 3): the Morse coverage network, trained after each
// reward update on every stored step of the labelled pairs, and MDQ, which picks a round's queries from
// uniform candidates by their coverage. Built only with ppe.morse, so runs without it draw nothing more.
#pragma once

#include <memory>
#include <string>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/mixture_query.h"
#include "surf/reward/morse_network.h"
#include "surf/reward/pair_store.h"

namespace surf {

reward::MorseConfig morse_config(const ExperimentConfig& config, int obs_dim, int action_dim);

class PpeCoverage {
 public:
  // Its own stream (derived from the learner's `stream_seed`), so the reward model's draws do not move and a
  // learner in another process draws the same numbers.
  PpeCoverage(const ExperimentConfig& config, int obs_dim, int action_dim, uint64_t stream_seed);

  const reward::MorseNetwork& morse() const { return *morse_; }
  // ppe.iterations Adam steps on the labelled pairs' steps (SURF's pseudo-labelled pairs never: coverage means
  // coverage by labels).
  reward::MorseTrainStats train(const reward::PairStore& labelled);
  // True when MDQ replaces the round's sampler: ppe.mdq and a trained Morse net (never the first round).
  bool replaces_sampler() const { return mdq_enabled_ && morse_->trained(); }
  // ppe.candidates * max_queries uniform pairs of `length` steps from the pool (drawn from `rng`, the
  // learner's), filtered by MDQ to max_queries pairs, the floor(kappa b) uncovered ones first. With
  // ppe.mdq_pool, MDQ draws from every segment of the pool instead, scored from D_m (docs/ppe.md §4).
  reward::SegmentPairs queries(const reward::EpisodeStore& episodes, int length, int max_queries, Rng& rng);
  // P_out pairs of the last queries() call (-1 before any).
  int last_out_of_distribution() const { return last_out_; }

  // One file: the network (weights, Adam, iterations) and the stream's state. load() needs the same config.
  void save(const std::string& path) const;
  void load(const std::string& path);

 private:
  // D_m = the per-step M of every pool episode, for the current net (computed when MDQ runs: the net trains
  // only after a round's labels, so this equals a cache filled at collection and relabelled after training).
  reward::SegmentPairs pool_queries(const reward::EpisodeStore& episodes, int length, int max_queries, Rng& rng);

  bool mdq_enabled_, mdq_pool_;
  int iterations_, candidates_;
  reward::MixtureQueryConfig mdq_;
  Rng rng_;
  std::unique_ptr<reward::MorseNetwork> morse_;
  int last_out_ = -1;
};

}  // namespace surf
