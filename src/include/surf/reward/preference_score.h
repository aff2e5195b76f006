// How well a reward model orders segments it was not trained on: held-out pairs cut from episodes with their
// true order, the fraction the model orders the same way, and the correlation of predicted and true segment
// returns. Used by the label-efficiency benchmark and by surf_score_reward.
#pragma once

#include <vector>

#include "surf/common/rng.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/reward_ensemble.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

struct HeldOutPairs {
  SegmentPairs pairs;
  std::vector<int> second_better;  // 1 iff the second segment's true return is larger
};

// `count` pairs of `length`-step segments cut by EpisodeStore::sample_pairs; pairs whose true returns are
// exactly equal are redrawn (their order is undefined). Throws as sample_pairs does (no episode, too short).
HeldOutPairs make_held_out_pairs(const EpisodeStore& episodes, int count, int length, Rng& rng);

// Pairs whose first segment comes from `first` and second from `second` (two runs' episodes, say a plateaued
// policy's and a better one's), ties redrawn as above. No origins: their episode numbers would name two stores.
HeldOutPairs make_cross_pairs(const EpisodeStore& first, const EpisodeStore& second, int count, int length,
                              Rng& rng);

struct PreferenceScore {
  double accuracy = 0.0;      // fraction of pairs ordered as the true returns (a predicted tie counts as "first")
  double return_pearson = 0;  // Pearson correlation of predicted and true segment returns over both segments
  double predicted_second = 0;  // fraction of pairs whose second segment the model rates higher
  double true_second = 0;       // fraction whose second segment has the higher true return
  int pairs = 0;
};

// Scores the ensemble-mean reward (summed per segment) on `held_out`.
PreferenceScore score_preferences(RewardEnsemble& ensemble, const HeldOutPairs& held_out);

}  // namespace surf::reward
