#include "surf/loop/preference_learner.h"

#include "surf/loop/ensemble_reward.h"

#include "surf/reward/label_coverage.h"
#include "surf/reward/preference_score.h"

#include <cmath>
#include <chrono>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/nn/serialize.h"
#include "surf/reward/query_sampler.h"

namespace surf {

const char* to_string(LearnerStage stage) { return stage == LearnerStage::kTeacher ? "teacher" : "training"; }

double LearnerProgress::eta_seconds() const {
  if (stage != LearnerStage::kTraining || steps_done <= 0 || steps_planned < steps_done)
    return std::numeric_limits<double>::quiet_NaN();
  return stage_seconds / double(steps_done) * double(steps_planned - steps_done);
}

float RewardLearning::predict_with_bonus(const Eigen::VectorXf&, const Eigen::VectorXf&, float&) {
  throw std::runtime_error("this reward learner does not provide per-member rewards, which rune.bonus needs");
}

void RewardLearning::load(const std::string& prefix) {
  throw std::runtime_error(str("this reward learner cannot be restored from a checkpoint (", prefix, ")"));
}

namespace {

constexpr int64_t kPairCapacity = 500000;  // the reference's ring size (never reached)

constexpr uint32_t kLearnerStateVersion = 1;

}  // namespace

uint64_t learner_stream_seed(uint64_t run_seed) {
  Rng run(run_seed);
  run.split();  // the agent's
  return run.split();
}

PreferenceLearner::PreferenceLearner(const ExperimentConfig& config, int obs_dim, int action_dim,
                                     int episode_length, uint64_t stream_seed)
    : config_(config),
      surf_(config.learner_method() == "surf"),
      obs_dim_(obs_dim),
      action_dim_(action_dim),
      episode_length_(episode_length),
      segment_(segment_geometry(config)),
      segment_length_(segment_.stored_steps()),
      rng_(stream_seed),
      episodes_(obs_dim, action_dim, config.feedback.pool),
      labelled_(segment_length_, obs_dim + action_dim, kPairCapacity, true),
      unlabelled_(segment_length_, obs_dim + action_dim, kPairCapacity, false),
      teacher_(teacher_config(config, segment_, episode_length)),
      scheme_(reward::parse_query_scheme(config.feedback.sampler)) {
  require(config.learner_method() == "pebble" || config.learner_method() == "surf",
          str("PreferenceLearner: method must be pebble, surf or qpa, got ", config.method));
  require(segment_length_ < episode_length,
          str("segments of ", segment_length_, " steps do not fit episodes of ", episode_length));
  Rng init(rng_.split());
  ensemble_ = std::make_unique<reward::RewardEnsemble>(reward_ensemble_config(config, obs_dim, action_dim), init);
  if (config.ppe.morse) coverage_ = std::make_unique<PpeCoverage>(config, obs_dim, action_dim, stream_seed);
}

void PreferenceLearner::add_step(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float true_reward,
                                 bool done) {
  episodes_.add(obs, action, true_reward, done);
}

float PreferenceLearner::predict(const Eigen::VectorXf& obs, const Eigen::VectorXf& action) {
  return ensemble_reward(*ensemble_, obs, action, step_features_);
}

float PreferenceLearner::predict_with_bonus(const Eigen::VectorXf& obs, const Eigen::VectorXf& action, float& bonus) {
  return ensemble_reward(*ensemble_, obs, action, step_features_, &bonus);
}

void PreferenceLearner::relabel(rl::ReplayBuffer& buffer) { relabel_with_ensemble(*ensemble_, buffer); }

FeedbackRoundStats PreferenceLearner::feedback_round(int max_queries, const std::deque<double>& recent_true_returns) {
  const reward::SegmentPairs& queries = begin_round(max_queries);
  teacher_.update_thresholds(std::vector<double>(recent_true_returns.begin(), recent_true_returns.end()),
                             rounds_ == 0);
  Rng teacher_rng(teacher::teacher_round_seed(config_.seed, rounds_));
  const auto teacher_start = std::chrono::steady_clock::now();
  const std::vector<teacher::Preference> answers = teacher_.label(queries.reward_first, queries.reward_second, teacher_rng);
  LearnerProgress p;
  p.round = rounds_;
  p.stage = LearnerStage::kTeacher;
  p.asked = p.answered = queries.size();
  p.stage_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - teacher_start).count();
  report(p);
  if (answers_sink_)
    answers_sink_(RoundAnswers{rounds_, static_cast<uint64_t>(total_feedback_) + 1, &queries, &answers,
                               config_.feedback.teacher, segment_});
  return complete_round(answers);
}

std::string PreferenceLearner::round_refusal(int max_queries) const {
  if (round_open_) return str("feedback round ", rounds_, " is already open");
  if (max_queries <= 0) return "feedback round: max_queries must be > 0";
  if (episodes_.num_episodes() == 0) return "feedback round: no complete episode to cut queries from yet";
  // Episodes a divergence cut short are skipped by the sampler; it needs one of at least L + 1 steps.
  if (episodes_.sampleable_episodes(segment_length_) == 0)
    return str("feedback round: none of the ", episodes_.num_episodes(), " complete episodes has the ",
               segment_length_ + 1, " steps a query segment needs");
  return "";
}

const reward::SegmentPairs& PreferenceLearner::begin_round(int max_queries) {
  const std::string refusal = round_refusal(max_queries);
  require(refusal.empty(), refusal);
  round_start_ = std::chrono::steady_clock::now();
  reward::QuerySamplingConfig sampling;
  sampling.scheme = scheme_;
  sampling.segment_length = segment_length_;
  sampling.large_batch = config_.feedback.oversampling;
  if (coverage_ && coverage_->replaces_sampler())  // PPE's MDQ; the first round (no labels yet) keeps the sampler
    open_queries_ = coverage_->queries(episodes_, segment_length_, max_queries, rng_);
  else
    open_queries_ = reward::sample_queries(episodes_, *ensemble_, labelled_, sampling, max_queries, rounds_ == 0, rng_);
  round_open_ = true;
  open_newest_episode_ = episodes_.evicted() + episodes_.num_episodes() - 1;
  return open_queries_;
}

void PreferenceLearner::measure_queries(const reward::SegmentPairs& queries, FeedbackRoundStats& stats) {
  const int w0 = segment_.label_start(), h = segment_.label_steps;
  if (queries.size() == 0 || queries.reward_first.cols() < w0 + h) return;  // no true rewards to judge by
  reward::HeldOutPairs window;  // the pairs with distinct true returns, cut to the labelled window
  std::vector<int> kept;
  double gap = 0;
  for (int i = 0; i < queries.size(); ++i) {
    const double r0 = queries.reward_first.row(i).segment(w0, h).sum();
    const double r1 = queries.reward_second.row(i).segment(w0, h).sum();
    if (r0 == r1) continue;
    kept.push_back(i);
    window.second_better.push_back(r1 > r0 ? 1 : 0);
    gap += std::abs(r1 - r0) / h;
  }
  if (kept.empty()) return;
  const int n = static_cast<int>(kept.size());
  window.pairs = reward::SegmentPairs(n, h, queries.feature_dim);
  for (int k = 0; k < n; ++k) {
    const int64_t from = static_cast<int64_t>(kept[k]) * queries.length + w0, to = static_cast<int64_t>(k) * h;
    window.pairs.first.middleRows(to, h) = queries.first.middleRows(from, h);
    window.pairs.second.middleRows(to, h) = queries.second.middleRows(from, h);
    window.pairs.reward_first.row(k) = queries.reward_first.row(kept[k]).segment(w0, h);
    window.pairs.reward_second.row(k) = queries.reward_second.row(kept[k]).segment(w0, h);
  }
  stats.query_model_accuracy = reward::score_preferences(*ensemble_, window).accuracy;
  stats.query_reward_gap = gap / n;
  if (static_cast<int>(queries.origins.size()) == queries.size()) {
    double age = 0;
    for (int i : kept) {
      const reward::PairOrigin& o = queries.origins[static_cast<size_t>(i)];
      age += 0.5 * static_cast<double>((open_newest_episode_ - o.episode_first) + (open_newest_episode_ - o.episode_second));
    }
    stats.query_episode_age = age / n;
  }
}

FeedbackRoundStats PreferenceLearner::complete_round(const std::vector<teacher::Preference>& answers) {
  require(round_open_, "feedback round: no round is open");
  const reward::SegmentPairs& queries = open_queries_;
  require(int(answers.size()) == queries.size(),
          str("feedback round ", rounds_, ": ", answers.size(), " answers for ", queries.size(), " queries"));
  FeedbackRoundStats stats;
  stats.round = rounds_;
  stats.asked = queries.size();
  stats.labelled = labelled_.add_labelled(queries, answers);
  total_feedback_ += stats.asked;
  labelled_feedback_ += stats.labelled;

  // How often the teacher agreed with the true order over the labelled window (1 for the oracle).
  int judged = 0, agreed = 0;
  const int w0 = segment_.label_start(), h = segment_.label_steps;
  for (int i = 0; i < queries.size(); ++i) {
    if (answers[i] != teacher::Preference::kFirst && answers[i] != teacher::Preference::kSecond) continue;
    const double r0 = queries.reward_first.row(i).segment(w0, h).sum();
    const double r1 = queries.reward_second.row(i).segment(w0, h).sum();
    ++judged;
    agreed += ((r0 < r1) == (answers[i] == teacher::Preference::kSecond)) ? 1 : 0;
  }
  stats.teacher_agreement = judged > 0 ? static_cast<double>(agreed) / judged : 0.0;

  if (surf_ && config_.surf.ssl && config_.surf.unlabelled_ratio > 0)
    unlabelled_.add(episodes_.sample_pairs(stats.asked * config_.surf.unlabelled_ratio, segment_length_, rng_));
  stats.unlabelled_pairs = static_cast<int>(unlabelled_.size());

  // The score pairs come from their own stream (the learner's draws, and so the run, are the same with or
  // without them) and inference does not touch the training state.
  reward::HeldOutPairs score_pairs;
  const bool score = labelled_.size() > 0 && episodes_.sampleable_episodes(config_.feedback.segment) > 0;
  if (score) {
    Rng score_rng(config_.seed * 1000003ull + 7919ull * static_cast<uint64_t>(rounds_ + 1));
    score_pairs = reward::make_held_out_pairs(episodes_, kModelScorePairs, segment_.label_steps, score_rng);
    stats.model_accuracy_before = reward::score_preferences(*ensemble_, score_pairs).accuracy;
  }
  measure_queries(queries, stats);  // inference only, no draws: the run is the same without it
  stats.label_distance = reward::label_distance(episodes_, labelled_);
  if (labelled_.size() > 0) {
    const auto training_start = std::chrono::steady_clock::now();
    const reward::UpdateProgress progress = [&](int64_t done, int64_t planned, double accuracy) {
      LearnerProgress p;
      p.round = rounds_;
      p.stage = LearnerStage::kTraining;
      p.asked = stats.asked;
      p.answered = stats.asked;
      p.steps_done = done;
      p.steps_planned = planned;
      p.accuracy = accuracy;
      p.stage_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - training_start).count();
      report(p);
    };
    if (uses_iteration_walk(config_)) {
      reward::SurfUpdateConfig u = surf_update_config(config_, segment_);
      u.ssl = u.ssl && unlabelled_.size() > 0;
      u.progress = progress;
      stats.update = reward::surf_update(*ensemble_, labelled_, u.ssl ? &unlabelled_ : nullptr, u, rng_);
    } else {
      reward::PebbleUpdateConfig u = pebble_update_config(config_, segment_);
      u.progress = progress;
      stats.update = reward::pebble_update(*ensemble_, labelled_, u, rng_);
    }
    if (coverage_) coverage_->train(labelled_);  // PPE App. F.2: after the reward update
  }
  if (score) stats.model_accuracy_after = reward::score_preferences(*ensemble_, score_pairs).accuracy;
  ++rounds_;
  round_open_ = false;
  open_queries_ = reward::SegmentPairs();
  stats.total_feedback = total_feedback_;
  stats.labelled_feedback = labelled_feedback_;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - round_start_).count();
  return stats;
}

void PreferenceLearner::save(const std::string& prefix) const {
  require(!round_open_, str("PreferenceLearner: cannot save while feedback round ", rounds_, " is open"));
  ensemble_->save(prefix + "reward.ckpt");
  labelled_.save(prefix + "labelled_pairs.ckpt");
  if (surf_) unlabelled_.save(prefix + "unlabelled_pairs.ckpt");
  episodes_.save(prefix + "episodes.ckpt");
  if (coverage_) coverage_->save(prefix + "morse.ckpt");
  nn::BinaryWriter out;
  out.text("method", config_.method);
  out.i64("obs_dim", obs_dim_);
  out.i64("action_dim", action_dim_);
  out.i64("segment_length", segment_length_);
  std::ostringstream rng_state;
  Rng copy = rng_;  // engine() is non-const; streaming a copy writes the same state
  rng_state << copy.engine();
  out.text("rng", rng_state.str());
  out.i64("rounds", rounds_);
  out.i64("total_feedback", total_feedback_);
  out.i64("labelled_feedback", labelled_feedback_);
  out.save(prefix + "learner.ckpt", "preference_learner", kLearnerStateVersion);
}

void PreferenceLearner::load(const std::string& prefix) {
  require(!round_open_, "PreferenceLearner: cannot load while a feedback round is open");
  const std::string state_path = prefix + "learner.ckpt";
  nn::BinaryReader in(state_path, "preference_learner", kLearnerStateVersion);
  const std::string method = in.text("method");
  const int64_t obs_dim = in.i64("obs_dim"), action_dim = in.i64("action_dim"),
                length = in.i64("segment_length");
  if (method != config_.method || obs_dim != obs_dim_ || action_dim != action_dim_ ||
      length != segment_length_)
    throw std::runtime_error(str("learner checkpoint '", state_path, "' is of method ", method, " (obs ",
                                 obs_dim, ", action ", action_dim, ", segments ", length, "), this learner ",
                                 config_.method, " (obs ", obs_dim_, ", action ", action_dim_, ", segments ",
                                 segment_length_, ")"));
  std::istringstream rng_state(in.text("rng"));
  std::mt19937_64 engine;
  rng_state >> engine;
  if (rng_state.fail())
    throw std::runtime_error(str("learner checkpoint '", state_path, "': unreadable RNG state"));
  const int64_t rounds = in.i64("rounds"), total = in.i64("total_feedback"),
                labelled = in.i64("labelled_feedback");
  in.expect_end();
  require(rounds >= 0 && total >= 0 && labelled >= 0 && labelled <= total,
          str("learner checkpoint '", state_path, "': inconsistent counters"));
  // The big parts may throw (each file is checked); the counters are set only when all of them loaded.
  ensemble_->load(prefix + "reward.ckpt");
  labelled_.load(prefix + "labelled_pairs.ckpt");
  if (surf_) unlabelled_.load(prefix + "unlabelled_pairs.ckpt");
  episodes_.load(prefix + "episodes.ckpt");
  if (coverage_) coverage_->load(prefix + "morse.ckpt");
  rng_.engine() = engine;
  rounds_ = static_cast<int>(rounds);
  total_feedback_ = static_cast<int>(total);
  labelled_feedback_ = static_cast<int>(labelled);
}

}  // namespace surf
