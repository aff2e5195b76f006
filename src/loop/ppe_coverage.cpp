#include "surf/loop/ppe_coverage.h"

#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/nn/precision.h"
#include "surf/nn/serialize.h"

namespace surf {
namespace {
constexpr uint32_t kCoverageVersion = 1;
}  // namespace

reward::MorseConfig morse_config(const ExperimentConfig& c, int obs_dim, int action_dim) {
  reward::MorseConfig m;
  m.obs_dim = obs_dim;
  m.action_dim = action_dim;
  m.hidden = c.ppe.hidden;
  m.lambda = static_cast<float>(c.ppe.lambda);
  m.uniform_actions = c.ppe.uniform_actions;
  m.batch_size = c.ppe.batch;
  m.lr = static_cast<float>(c.ppe.lr);
  m.precision = nn::parse_precision(c.precision);
  return m;
}

PpeCoverage::PpeCoverage(const ExperimentConfig& config, int obs_dim, int action_dim, uint64_t stream_seed)
    : mdq_enabled_(config.ppe.mdq),
      mdq_pool_(config.ppe.mdq_pool),
      iterations_(config.ppe.iterations),
      candidates_(config.ppe.candidates),
      rng_(stream_seed * 1000003ull + 4099ull) {
  require(config.ppe.morse, "PpeCoverage: ppe.morse is off");
  mdq_.kappa = config.ppe.kappa;
  mdq_.validate();
  Rng init(rng_.split());
  morse_ = std::make_unique<reward::MorseNetwork>(morse_config(config, obs_dim, action_dim), init);
}

reward::MorseTrainStats PpeCoverage::train(const reward::PairStore& labelled) {
  return morse_->train(reward::MorseNetwork::labelled_steps(labelled), iterations_, rng_);
}

reward::SegmentPairs PpeCoverage::queries(const reward::EpisodeStore& episodes, int length, int max_queries,
                                          Rng& rng) {
  require(replaces_sampler(), "PpeCoverage: MDQ needs ppe.mdq and a trained Morse network");
  if (mdq_pool_) return pool_queries(episodes, length, max_queries, rng);
  const reward::SegmentPairs candidates = episodes.sample_pairs(candidates_ * max_queries, length, rng);
  const Eigen::VectorXf m_first = morse_->uncertainty(candidates.first);
  const Eigen::VectorXf m_second = morse_->uncertainty(candidates.second);
  return reward::mixture_queries_from_pairs(candidates, m_first, m_second, max_queries, mdq_, rng, &last_out_);
}

reward::SegmentPairs PpeCoverage::pool_queries(const reward::EpisodeStore& episodes, int length, int max_queries,
                                               Rng& rng) {
  reward::StepUncertaintyCache d_m;
  for (int i = 0; i < episodes.num_episodes(); ++i) {
    if (episodes.episode_length(i) <= length) continue;  // a diverged episode too short for a segment
    const Eigen::VectorXf m = morse_->uncertainty(episodes.episode_features(i));
    d_m.set_episode(episodes.evicted() + i, std::vector<float>(m.data(), m.data() + m.size()));
  }
  const std::vector<reward::SegmentRef> segments = d_m.all_segments(length);
  const reward::MixtureQueries chosen =
      reward::mixture_queries(segments, d_m.segment_scores(segments, length), max_queries, mdq_, rng);
  last_out_ = chosen.out_of_distribution;
  return episodes.cut_pairs(chosen.pairs, length);
}

void PpeCoverage::save(const std::string& path) const {
  nn::BinaryWriter out;
  morse_->write(out);
  std::ostringstream state;
  Rng copy = rng_;  // engine() is non-const; streaming a copy writes the same state
  state << copy.engine();
  out.text("rng", state.str());
  out.i64("last_out_of_distribution", last_out_);
  out.save(path, "ppe_coverage", kCoverageVersion);
}

void PpeCoverage::load(const std::string& path) {
  nn::BinaryReader in(path, "ppe_coverage", kCoverageVersion);
  // Into a copy first: a bad file leaves this object as it was.
  reward::MorseNetwork net(*morse_);
  net.read(in);
  std::istringstream state(in.text("rng"));
  std::mt19937_64 engine;
  state >> engine;
  if (state.fail()) throw std::runtime_error(str("ppe coverage checkpoint '", path, "': unreadable RNG state"));
  const int64_t last_out = in.i64("last_out_of_distribution");
  in.expect_end();
  morse_ = std::make_unique<reward::MorseNetwork>(net);
  rng_.engine() = engine;
  last_out_ = static_cast<int>(last_out);
}

}  // namespace surf
