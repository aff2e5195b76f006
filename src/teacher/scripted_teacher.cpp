#include "surf/teacher/scripted_teacher.h"

#include <cmath>
#include <numeric>

#include "surf/common/check.h"

namespace surf::teacher {

TeacherConfig teacher_preset(const std::string& name) {
  TeacherConfig config;
  if (name == "oracle") return config;
  if (name == "noisy") {
    config.beta = 1.0;
  } else if (name == "myopic") {
    config.gamma = 0.9;
  } else if (name == "mistake") {
    config.eps_mistake = 0.1;
  } else if (name == "skip") {
    config.eps_skip = 0.1;
  } else if (name == "equal") {
    config.eps_equal = 0.1;
  } else {
    throw std::invalid_argument(
        str("unknown teacher preset '", name, "' (expected oracle|noisy|myopic|mistake|skip|equal)"));
  }
  return config;
}

std::vector<std::string> teacher_preset_names() { return {"oracle", "noisy", "myopic", "mistake", "skip", "equal"}; }

ScriptedTeacher::ScriptedTeacher(TeacherConfig config) : config_(config) {
  require(std::isfinite(config_.beta), "teacher beta must be finite");
  require(config_.gamma > 0.0 && config_.gamma <= 1.0, str("teacher gamma must be in (0, 1], got ", config_.gamma));
  require(config_.eps_mistake >= 0.0 && config_.eps_mistake <= 1.0,
          str("teacher eps_mistake must be in [0, 1], got ", config_.eps_mistake));
  require(config_.eps_skip >= 0.0, str("teacher eps_skip must be >= 0, got ", config_.eps_skip));
  require(config_.eps_equal >= 0.0, str("teacher eps_equal must be >= 0, got ", config_.eps_equal));
  config_.segment.validate();
  require(config_.episode_length > 0, "teacher episode_length must be > 0");
}

void ScriptedTeacher::update_thresholds(const std::vector<double>& recent_true_returns, bool first_round) {
  require(!recent_true_returns.empty(), "teacher thresholds need at least one recent true return");
  for (double r : recent_true_returns) require(std::isfinite(r), "recent true return is not finite");
  const double mean =
      std::accumulate(recent_true_returns.begin(), recent_true_returns.end(), 0.0) / recent_true_returns.size();
  const double margin = mean * config_.segment.label_steps / config_.episode_length;
  const bool square = config_.threshold_double_multiplication && !first_round;
  skip_threshold_ = margin * config_.eps_skip * (square ? config_.eps_skip : 1.0);
  equal_threshold_ = margin * config_.eps_equal * (square ? config_.eps_equal : 1.0);
}

void ScriptedTeacher::set_thresholds(double skip_threshold, double equal_threshold) {
  require(std::isfinite(skip_threshold) && std::isfinite(equal_threshold), "teacher thresholds must be finite");
  skip_threshold_ = skip_threshold;
  equal_threshold_ = equal_threshold;
}

std::vector<Preference> ScriptedTeacher::label(const RewardMatrix& rewards_first,
                                               const RewardMatrix& rewards_second, Rng& rng) const {
  require(rewards_first.rows() == rewards_second.rows() && rewards_first.cols() == rewards_second.cols(),
          str("teacher: reward shapes differ: [", rewards_first.rows(), " x ", rewards_first.cols(), "] vs [",
              rewards_second.rows(), " x ", rewards_second.cols(), "]"));
  require(rewards_first.allFinite() && rewards_second.allFinite(), "teacher: rewards contain NaN or inf");
  const int n = static_cast<int>(rewards_first.rows());
  const int steps = static_cast<int>(rewards_first.cols());
  const int start = config_.segment.label_start();
  const int length = config_.segment.label_steps;
  require(steps == config_.segment.stored_steps(),
          str("teacher: segments of ", steps, " steps, but the teacher judges steps ", start, "+", length,
              " of segments of ", config_.segment.stored_steps()));

  auto window_sum = [&](const RewardMatrix& r, int i) { return r.row(i).segment(start, length).cast<double>().sum(); };
  std::vector<Preference> out(n, Preference::kSkip);
  std::vector<int> kept;
  for (int i = 0; i < n; ++i) {
    const double best = std::max(window_sum(rewards_first, i), window_sum(rewards_second, i));
    // The filter is active only for a positive threshold (as the reference); max <= threshold is dropped.
    if (skip_threshold_ > 0.0 && !(best > skip_threshold_)) continue;
    kept.push_back(i);
  }

  const bool recompute_whole = skip_threshold_ > 0.0 && config_.skip_recomputes_whole_segment;
  for (int i : kept) {
    const double r0 = recompute_whole ? rewards_first.row(i).cast<double>().sum() : window_sum(rewards_first, i);
    const double r1 = recompute_whole ? rewards_second.row(i).cast<double>().sum() : window_sum(rewards_second, i);
    const bool equal = std::abs(r0 - r1) < equal_threshold_;

    // Myopic weighted sums over the labelled window: last step weight 1, first step gamma^(H-1).
    double w0 = 0.0, w1 = 0.0, weight = 1.0;
    for (int t = length - 1; t >= 0; --t) {
      w0 += weight * rewards_first(i, start + t);
      w1 += weight * rewards_second(i, start + t);
      weight *= config_.gamma;
    }
    int y;
    if (config_.beta <= 0.0) {
      y = w0 < w1 ? 1 : 0;  // ties -> first
    } else {
      const double p_second = 1.0 / (1.0 + std::exp(-config_.beta * (w1 - w0)));
      y = rng.uniform() < p_second ? 1 : 0;
    }
    if (rng.uniform() <= config_.eps_mistake) y = 1 - y;
    out[i] = equal ? Preference::kEqual : (y == 1 ? Preference::kSecond : Preference::kFirst);
  }
  return out;
}

uint64_t teacher_round_seed(uint64_t run_seed, int feedback_round) {
  require(feedback_round >= 0, str("teacher_round_seed: round must be >= 0, got ", feedback_round));
  // splitmix64 of (seed, round): well-mixed, independent of every other stream of the run.
  uint64_t x = run_seed * 0xD1B54A32D192ED03ull + static_cast<uint64_t>(feedback_round) + 0x7465616368657221ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace surf::teacher
