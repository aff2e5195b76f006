// One round's query sampling (spec §3): candidates cut from the episode store, scored by the reward ensemble
// and selected by the round's scheme. The first round is always uniform.
#pragma once

#include "surf/common/rng.h"
#include "surf/reward/episode_store.h"
#include "surf/reward/pair_store.h"
#include "surf/reward/query_selection.h"
#include "surf/reward/reward_ensemble.h"

namespace surf::reward {

struct QuerySamplingConfig {
  QueryScheme scheme = QueryScheme::kDisagreement;  // feed_type 1, as PEBBLE and SURF in the paper
  int segment_length = 50;                          // 50 PEBBLE, 60 SURF (scores use the whole segment)
  int large_batch = 10;                             // candidates per query for non-uniform schemes
};

// Returns the M selected pairs. `labelled` (pairs labelled so far, same segment length) is used by the
// k-center schemes only. Throws if the episode store has no complete episode.
SegmentPairs sample_queries(const EpisodeStore& episodes, RewardEnsemble& ensemble, const PairStore& labelled,
                            const QuerySamplingConfig& config, int num_queries, bool first_round, Rng& rng);

}  // namespace surf::reward
