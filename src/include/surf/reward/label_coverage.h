// How well the labels cover where the policy goes now (issue 18's "the policy's state coverage"): the mean
// distance from the policy's latest states to the nearest state of a labelled segment. A reward model is
// trained on the labelled states only, so the larger this distance, the more of the agent's current
// behaviour it judges by extrapolation (QPA's and PPE's argument).
#pragma once

#include "surf/nn/tensor.h"

namespace surf::reward {

class EpisodeStore;
class PairStore;

// For each row of `recent` (states, [n, d]) the distance to the nearest row of `labelled` ([m, d]) in units of
// `recent`'s per-dimension population std, as the root mean square over the dimensions that vary in `recent`
// (constant ones, e.g. Meta-world's zero goal slot, are left out), averaged over the rows. 0 when every recent
// state is labelled; NaN when either set is empty or no dimension varies.
double mean_nearest_distance(const nn::Matrix& recent, const nn::Matrix& labelled);

// mean_nearest_distance of the observations of the latest `episodes_back` complete episodes (evenly strided to at
// most `max_states` states, no random draws) to those of every step of both segments of every labelled pair.
double label_distance(const EpisodeStore& episodes, const PairStore& labelled, int episodes_back = 10,
                      int max_states = 2000);

}  // namespace surf::reward
