// PPE's mixture-distribution query MDQ (docs/ppe.md §4): of a round's b queries, floor(kappa b) pairs have both
// segments drawn from P_out (uncovered segments) and the rest from P_in (covered ones). A segment's score is its
// in-distribution-ness s = 1 - mean of the per-step Morse uncertainty M over its steps (in [0, 1]);
// P_in(tau) ∝ s(tau), P_out(tau) ∝ 1 - s(tau) over the candidate segments. By default a round uses every
// candidate segment at most once (no pair compares a segment with itself, no segment is asked twice).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "surf/common/rng.h"
#include "surf/reward/segment_pairs.h"

namespace surf::reward {

// One candidate segment: the episode number as in PairOrigin (EpisodeStore::evicted() + stored index) and its
// start step; the length is the round's segment length.
struct SegmentRef {
  int64_t episode = 0, start = 0;
  bool operator==(const SegmentRef& o) const { return episode == o.episode && start == o.start; }
};

struct MixtureQueryConfig {
  double kappa = 0.5;              // share of P_out pairs (PPE Tab. 11)
  bool with_replacement = false;   // true: segments may recur across pairs (never twice in one pair)
  void validate() const;           // throws std::invalid_argument naming the field
};

// Pairs drawn from P_out come first.
struct MixtureQueries {
  std::vector<PairOrigin> pairs;
  int out_of_distribution = 0;  // = floor(kappa * b): pairs[0 .. this) are P_out pairs
};

// floor(kappa * b) (with a tolerance for kappa * b landing a hair below an integer in floating point).
int out_of_distribution_pairs(double kappa, int num_queries);

// D_m: the cached per-step M of the query pool's episodes, keyed by episode number. Filled when a step is
// collected (EXT computes M anyway) or recomputed for whole episodes after each Morse training.
class StepUncertaintyCache {
 public:
  // Replaces the episode's values (one per step, each in [0, 1]; throws otherwise).
  void set_episode(int64_t episode, std::vector<float> values);
  // FIFO eviction with the episode store: forgets every episode numbered below `first_kept`.
  void drop_before(int64_t first_kept);
  bool contains(int64_t episode) const { return steps_.count(episode) > 0; }
  int num_episodes() const { return static_cast<int>(steps_.size()); }
  // s = 1 - mean M over steps [start, start + length); throws if the episode is unknown or too short.
  double segment_score(const SegmentRef& segment, int length) const;
  std::vector<double> segment_scores(const std::vector<SegmentRef>& segments, int length) const;
  // Every segment the episode store's sampler can cut (starts 0 .. T - L - 1), of every cached episode.
  std::vector<SegmentRef> all_segments(int length) const;

 private:
  std::map<int64_t, std::vector<float>> steps_;
};

// The descriptor-level MDQ: `scores` (in [0, 1], one per candidate) give P_in and P_out; returns
// `num_queries` pairs. If every candidate has zero weight under a distribution (all scores 1 for P_out, all 0
// for P_in), that distribution falls back to uniform. Throws if there are too few candidates (2 b without
// replacement, 2 with), on a score outside [0, 1] or on mismatched sizes.
MixtureQueries mixture_queries(const std::vector<SegmentRef>& candidates, const std::vector<double>& scores,
                               int num_queries, const MixtureQueryConfig& config, Rng& rng);

// MDQ as a post-filter on another sampler's candidates (e.g. EpisodeStore::sample_pairs of large_batch * b
// pairs): its 2n segments are the candidates, scored from the per-step M of their rows ([n * L] each, row
// order of `candidates.first` / `.second`, e.g. MorseNetwork::uncertainty of those matrices). Returns the
// chosen pairs with features, rewards and origins; `out_of_distribution` (optional) gets the P_out count
// (those pairs come first).
SegmentPairs mixture_queries_from_pairs(const SegmentPairs& candidates, const Eigen::VectorXf& uncertainty_first,
                                        const Eigen::VectorXf& uncertainty_second, int num_queries,
                                        const MixtureQueryConfig& config, Rng& rng,
                                        int* out_of_distribution = nullptr);

}  // namespace surf::reward
