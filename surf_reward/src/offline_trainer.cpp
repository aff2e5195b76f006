#include "offline_trainer.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "surf/common/check.h"
#include "surf/common/json.h"
#include "surf/common/rng.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/loop/preference_learner.h"
#include "surf/nn/precision.h"

namespace surf_reward {
namespace {

using surf::json_number;
using surf::json_string;
using surf::require;
using surf::str;
using surf::reward::SegmentPairs;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Per-pair sums of the ensemble-mean reward over whole segments.
void predicted_returns(surf::reward::RewardEnsemble& ensemble, const SegmentPairs& pairs,
                       Eigen::VectorXd& first, Eigen::VectorXd& second) {
  const Eigen::VectorXf r0 = ensemble.predict(pairs.first), r1 = ensemble.predict(pairs.second);
  first.setZero(pairs.size());
  second.setZero(pairs.size());
  for (int i = 0; i < pairs.size(); ++i) {
    first(i) = r0.segment(int64_t(i) * pairs.length, pairs.length).cast<double>().sum();
    second(i) = r1.segment(int64_t(i) * pairs.length, pairs.length).cast<double>().sum();
  }
}

std::vector<int> permutation(int n, surf::Rng& rng) {
  std::vector<int> p(n);
  for (int i = 0; i < n; ++i) p[i] = i;
  for (int i = n - 1; i > 0; --i) std::swap(p[i], p[rng.integer(0, i)]);
  return p;
}

}  // namespace

OfflineMethod parse_offline_method(const std::string& name) {
  if (name == "surf") return OfflineMethod::kSurf;
  if (name == "pebble") return OfflineMethod::kPebble;
  if (name == "supervised") return OfflineMethod::kSupervised;
  if (name == "qpa") return OfflineMethod::kQpa;
  throw std::invalid_argument(str("method '", name, "' is none of surf, pebble, supervised, qpa"));
}

std::string to_string(OfflineMethod method) {
  switch (method) {
    case OfflineMethod::kSurf:
      return "surf";
    case OfflineMethod::kPebble:
      return "pebble";
    case OfflineMethod::kSupervised:
      return "supervised";
    case OfflineMethod::kQpa:
      return "qpa";
  }
  return "?";
}

surf::ExperimentConfig training_config(const surf::ExperimentConfig& recorded_run, OfflineMethod method,
                                       const std::vector<std::string>& overrides,
                                       const std::string& precision, std::optional<uint64_t> seed) {
  // A pixel run's reward model is a conv net on its frame stacks, and its reward settings are the pixel ones
  // (e.g. reward.surf_update counts iterations per labelled batch, not the state formula): no state model here.
  require(!recorded_run.pixels_run(),
          "train_offline: the recorded run learnt from pixels (observation: pixels); train_offline trains state "
          "reward models only, and the pixel reward model trains inside its run (docs/pixels.md, \"Not done\")");
  // QPA's values: a qpa or ppe run recorded them; any other run takes the shipped preset's.
  const bool has_qpa_values = recorded_run.method == "qpa" || recorded_run.method == "ppe";
  const surf::ExperimentConfig recorded =
      method == OfflineMethod::kQpa && !has_qpa_values
          ? surf::with_method_preset(recorded_run, "qpa", surf::default_experiment_config_path())
          : recorded_run;
  for (const auto& o : overrides) {
    require(o.rfind("task=", 0) != 0, str("--set ", o, ": the task is the bags' (", recorded.task, ")"));
    require(o.rfind("method=", 0) != 0, str("--set ", o, ": use --method"));
  }
  // The recorded configuration becomes the defaults of a one-task file, so the overrides go through the same
  // merging and key checks as a run's.
  std::ostringstream file;
  file << "defaults:\n";
  std::istringstream body(recorded.to_yaml());
  for (std::string line; std::getline(body, line);)
    if (line.rfind("preset:", 0) != 0 && !line.empty()) file << "  " << line << "\n";
  file << "tasks:\n  " << recorded.task << ": {}\npresets:\n  recorded: {}\n";
  // A method preset (qpa): its values are already expanded in the recorded configuration.
  if (recorded.method != recorded.learner_method()) file << "methods:\n  " << recorded.method << ": {}\n";
  static int counter = 0;
  const fs::path path =
      fs::temp_directory_path() / str("surf_train_offline_", ::getpid(), "_", counter++, ".yaml");
  {
    std::ofstream out(path);
    out << file.str();
    require(bool(out), str("cannot write ", path.string()));
  }
  surf::ExperimentConfig config;
  try {
    config = surf::load_experiment_config(path.string(), "recorded", overrides);
  } catch (...) {
    fs::remove(path);
    throw;
  }
  fs::remove(path);
  config.preset = recorded.preset;
  if (method != OfflineMethod::kQpa) config.method = method == OfflineMethod::kPebble ? "pebble" : "surf";
  if (method == OfflineMethod::kSupervised) config.surf.ssl = config.surf.tda = false;
  if (!precision.empty()) {
    surf::nn::parse_precision(precision);  // throws on an unknown name
    config.precision = precision;
  }
  if (seed) config.seed = *seed;
  config.validate();
  return config;
}

double label_accuracy(surf::reward::RewardEnsemble& ensemble, const SegmentPairs& pairs,
                      const std::vector<int>& labels, int& judged) {
  require(int(labels.size()) == pairs.size(), str(labels.size(), " labels for ", pairs.size(), " pairs"));
  Eigen::VectorXd r0, r1;
  predicted_returns(ensemble, pairs, r0, r1);
  int correct = 0;
  judged = 0;
  for (int i = 0; i < pairs.size(); ++i) {
    if (labels[i] != 0 && labels[i] != 1) continue;
    ++judged;
    correct += (r1(i) > r0(i) ? 1 : 0) == labels[i] ? 1 : 0;
  }
  return judged > 0 ? double(correct) / judged : kNaN;
}

OfflineTrainer::OfflineTrainer(const BagDataset& data, surf::ExperimentConfig config,
                               OfflineTrainerOptions options)
    : data_(data), config_(std::move(config)), options_(options) {
  require(config_.task == data.task(), str("config task ", config_.task, " but the bags are ", data.task()));
  require(options_.folds == 0 || options_.folds >= 2,
          str("--folds must be 0 (none) or >= 2, got ", options_.folds));
  require(options_.folds <= data.judged_pairs().size(),
          str(options_.folds, "-fold cross-validation needs at least ", options_.folds,
              " labelled pairs; the bags have ", data.judged_pairs().size()));
  require(options_.agreement_pairs >= 0, "agreement pairs must be >= 0");
  const int start = data.label_window_start(), steps = data.label_window_steps(),
            length = data.segment_length();
  judged_pairs_ = data.judged_pairs();
  for (auto p : data.preferences()) labels_.push_back(surf::teacher::label_value(p));
  if (options_.method != OfflineMethod::kSurf) {
    training_pairs_ = judged_pairs_;
    return;
  }
  require(data.has_whole_segments(),
          "method surf needs the recorded segments, but the bags mix segment shapes (PEBBLE and SURF runs): "
          "use --method pebble or supervised, or the bags of one method");
  require(length - steps == 2 * start && start >= config_.surf.crop && start > 0,
          str("method surf needs segments with a margin of at least surf.crop = ", config_.surf.crop,
              " steps on both sides of the judged window; the bags' ", length,
              "-step segments are judged on steps ", start, "+", steps,
              " (a PEBBLE run: use --method pebble or supervised)"));
  training_pairs_ = data.pairs();
  if (config_.surf.ssl && config_.surf.unlabelled_ratio > 0) {
    require(
        data.episodes().num_episodes() > 0,
        str("method surf with surf.ssl cuts its unlabelled pairs from the training episodes, but the bags "
            "have no complete episode on ",
            kTransitionsTopic, " (use --method supervised or --set surf.ssl=false)"));
    surf::Rng streams(config_.seed);  // the third stream of run()'s order: folds, agreement, unlabelled pool
    streams.split();
    streams.split();
    surf::Rng rng(streams.split());
    const int n = data.labels_received() * config_.surf.unlabelled_ratio;
    unlabelled_ =
        std::make_unique<surf::reward::PairStore>(length, data.pairs().feature_dim, std::max(1, n), false);
    unlabelled_->add(data.episodes().sample_pairs(n, length, rng));
  }
}

OfflineTrainer::~OfflineTrainer() = default;

surf::reward::RewardEnsemble& OfflineTrainer::model() {
  if (!final_) throw std::logic_error("OfflineTrainer::model() before run()");
  return *final_;
}

std::unique_ptr<surf::reward::RewardEnsemble> OfflineTrainer::new_ensemble(uint64_t seed) const {
  surf::Rng init(seed);
  return std::make_unique<surf::reward::RewardEnsemble>(
      surf::reward_ensemble_config(config_, data_.obs_dim(), data_.action_dim()), init);
}

surf::reward::RewardUpdateStats OfflineTrainer::train(surf::reward::RewardEnsemble& ensemble,
                                                      const std::vector<int>& indices, uint64_t seed) const {
  surf::reward::PairStore labelled(training_pairs_.length, training_pairs_.feature_dim,
                                   static_cast<int64_t>(indices.size()), true);
  std::vector<int> y;
  for (int i : indices) y.push_back(labels_[i]);
  labelled.add(training_pairs_.select(indices), y);
  surf::Rng rng(seed);
  if (options_.method == OfflineMethod::kPebble)
    return surf::reward::pebble_update(ensemble, labelled, surf::pebble_update_config(config_), rng);
  if (options_.method == OfflineMethod::kQpa) {  // as PreferenceLearner trains a qpa run's model
    const surf::SegmentGeometry window{training_pairs_.length, 0};
    if (!surf::uses_iteration_walk(config_))
      return surf::reward::pebble_update(ensemble, labelled, surf::pebble_update_config(config_, window), rng);
    return surf::reward::surf_update(ensemble, labelled, nullptr, surf::surf_update_config(config_, window), rng);
  }
  // supervised: SURF's update without pseudo-labels, crops or augmentation on the judged windows.
  const bool surf = options_.method == OfflineMethod::kSurf;
  const int judged = data_.label_window_steps();
  const surf::SegmentGeometry segment{judged, (training_pairs_.length - judged) / 2};
  surf::reward::SurfUpdateConfig u = surf::surf_update_config(config_, segment);
  u.ssl = surf && u.ssl && unlabelled_ && unlabelled_->size() > 0;
  u.tda = surf && u.tda;
  if (!surf) {
    u.crop.crop_range = 0;
    u.augmentation = surf::reward::StateAugmentationConfig{};
  }
  return surf::reward::surf_update(ensemble, labelled, u.ssl ? unlabelled_.get() : nullptr, u, rng);
}

void OfflineTrainer::train_coverage(OfflineReport& report, uint64_t seed) {
  const auto t0 = Clock::now();
  coverage_ = std::make_unique<surf::PpeCoverage>(config_, data_.obs_dim(), data_.action_dim(), seed);
  const int n = training_pairs_.size();
  surf::reward::PairStore labelled(training_pairs_.length, training_pairs_.feature_dim, std::max(1, n), true);
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  labelled.add(training_pairs_.select(all), labels_);
  const int per_round = std::max(1, config_.feedback.per_round);
  report.morse_trainings = std::max(1, (n + per_round - 1) / per_round);
  for (int k = 0; k < report.morse_trainings; ++k) report.morse = coverage_->train(labelled);
  report.morse_seconds = seconds_since(t0);
  if (options_.verbose)
    std::printf("Morse coverage net (ppe.morse): %d x %d Adam steps on %d labelled pairs, %.1f s, loss %.4f -> "
                "%.4f, mean M labelled %.3f / uniform actions %.3f\n",
                report.morse_trainings, report.morse.iterations, n, report.morse_seconds, report.morse.first_loss,
                report.morse.last_loss, report.morse.positive_uncertainty, report.morse.negative_uncertainty);
}

OfflineReport OfflineTrainer::run() {
  const auto start = Clock::now();
  OfflineReport report;
  report.method = to_string(options_.method);
  report.labelled_pairs = judged_pairs_.size();
  for (int y : labels_) report.equal_labels += y == -1 ? 1 : 0;
  report.unlabelled_pairs = unlabelled_ ? static_cast<int>(unlabelled_->size()) : 0;
  // Streams in this order: folds, agreement pairs, the unlabelled pool (constructor), the final model's
  // initialisation and update, then the same two per fold. So the final model does not depend on --folds.
  surf::Rng seeds(config_.seed);
  surf::Rng fold_rng(seeds.split());
  surf::Rng agreement_rng(seeds.split());
  seeds.split();
  const uint64_t final_init = seeds.split(), final_update = seeds.split();

  const int n = judged_pairs_.size(), k = options_.folds;
  const std::vector<int> order = permutation(n, fold_rng);
  double sum = 0.0, sum_sq = 0.0;
  int counted = 0;
  for (int f = 0; f < k; ++f) {
    const auto t0 = Clock::now();
    std::vector<int> train_idx, test_idx;
    for (int j = 0; j < n; ++j) ((int64_t(j) * k / n == f) ? test_idx : train_idx).push_back(order[j]);
    auto ensemble = new_ensemble(seeds.split());
    const auto stats = train(*ensemble, train_idx, seeds.split());
    std::vector<int> test_labels;
    for (int i : test_idx) test_labels.push_back(labels_[i]);
    FoldResult r;
    r.fold = f;
    r.train_pairs = static_cast<int>(train_idx.size());
    r.test_pairs = static_cast<int>(test_idx.size());
    r.accuracy = label_accuracy(*ensemble, judged_pairs_.select(test_idx), test_labels, r.judged);
    r.steps = stats.steps;
    r.seconds = seconds_since(t0);
    if (r.judged > 0) {
      sum += r.accuracy;
      sum_sq += r.accuracy * r.accuracy;
      ++counted;
    }
    if (options_.verbose)
      std::printf(
          "fold %d/%d: trained on %d pairs (%lld Adam steps, %.1f s); held-out accuracy %.3f on %d "
          "FIRST/SECOND labels of %d\n",
          f + 1, k, r.train_pairs, static_cast<long long>(r.steps), r.seconds, r.accuracy, r.judged,
          r.test_pairs);
    std::fflush(stdout);
    report.folds.push_back(r);
  }
  report.accuracy_mean = counted > 0 ? sum / counted : kNaN;
  report.accuracy_std =
      counted > 1 ? std::sqrt(std::max(0.0, (sum_sq - counted * report.accuracy_mean * report.accuracy_mean) /
                                                (counted - 1)))
                  : kNaN;

  const auto t0 = Clock::now();
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  final_ = new_ensemble(final_init);
  report.final_update = train(*final_, all, final_update);
  report.final_seconds = seconds_since(t0);
  if (options_.verbose) {
    std::printf("all %d labels: %lld Adam steps, %.1f s, training accuracy %.3f", n,
                static_cast<long long>(report.final_update.steps), report.final_seconds,
                report.final_update.accuracy);
    if (unlabelled_)
      std::printf(", confident unlabelled fraction %.3f, unlabelled loss %.4f",
                  report.final_update.confident_fraction, report.final_update.unlabelled_loss);
    std::printf("\n");
  }

  if (config_.ppe.morse) train_coverage(report, surf::Rng(final_update).split());

  report.agreement = kNaN;
  if (data_.episodes().num_episodes() > 0 && options_.agreement_pairs > 0) {
    const SegmentPairs pairs =
        data_.episodes().sample_pairs(options_.agreement_pairs, data_.label_window_steps(), agreement_rng);
    Eigen::VectorXd p0, p1;
    predicted_returns(*final_, pairs, p0, p1);
    int agreed = 0;
    for (int i = 0; i < pairs.size(); ++i) {
      const double t0_sum = pairs.reward_first.row(i).cast<double>().sum();
      const double t1_sum = pairs.reward_second.row(i).cast<double>().sum();
      if (t0_sum == t1_sum) continue;  // no true order
      ++report.agreement_pairs;
      agreed += ((p1(i) > p0(i)) == (t1_sum > t0_sum)) ? 1 : 0;
    }
    if (report.agreement_pairs > 0) report.agreement = double(agreed) / report.agreement_pairs;
    if (options_.verbose)
      std::printf("agreement with true returns: %.3f on %d random pairs of %d steps\n", report.agreement,
                  report.agreement_pairs, data_.label_window_steps());
  } else if (options_.verbose) {
    if (options_.agreement_pairs == 0)
      std::printf("agreement with true returns: not measured (--agreement-pairs 0)\n");
    else
      std::printf("agreement with true returns: not measured (no complete episode on %s)\n",
                  kTransitionsTopic);
  }
  report.total_seconds = seconds_since(start);
  std::fflush(stdout);
  return report;
}

void OfflineTrainer::check_output_folder(const std::string& dir) {
  require(!dir.empty(), "--out: empty folder name");
  if (!fs::exists(dir)) return;
  require(fs::is_directory(dir), str("--out ", dir, " exists and is not a folder"));
  require(fs::is_empty(dir), str("--out ", dir,
                                 " is not empty (it may hold a run or an earlier result): choose a "
                                 "new folder"));
}

void OfflineTrainer::write(const std::string& dir, const OfflineReport& r,
                           const std::vector<std::string>& bags) const {
  if (!final_) throw std::logic_error("OfflineTrainer::write() before run()");
  check_output_folder(dir);
  fs::create_directories(fs::path(dir) / "checkpoint");
  {
    std::ofstream config(fs::path(dir) / "config.yaml");
    config << "# resolved configuration of an offline reward training (train_offline, method " << r.method
           << "); commit: the recording run's\ncommit: "
           << (data_.commit().empty() ? "unknown" : data_.commit()) << "\n"
           << config_.to_yaml();
    require(config.good(), str("cannot write ", dir, "/config.yaml"));
  }
  final_->save((fs::path(dir) / "checkpoint" / "reward.ckpt").string());
  if (coverage_) coverage_->save((fs::path(dir) / "checkpoint" / "morse.ckpt").string());

  const auto& c = data_.counts();
  std::ostringstream j;
  j << "{\n  \"tool\": \"train_offline\",\n  \"method\": " << json_string(r.method)
    << ",\n  \"task\": " << json_string(config_.task) << ",\n  \"commit\": " << json_string(data_.commit())
    << ",\n  \"bags\": [";
  for (size_t i = 0; i < bags.size(); ++i) j << (i ? ", " : "") << json_string(bags[i]);
  j << "],\n  \"seed\": " << config_.seed << ",\n  \"precision\": " << json_string(config_.precision)
    << ",\n  \"model_precision\": " << json_string(surf::nn::to_string(final_->precision()))
    << ",\n  \"queries\": " << c.queries << ",\n  \"labels\": " << c.labels
    << ",\n  \"skipped_labels\": " << c.skipped << ",\n  \"labelled_pairs\": " << r.labelled_pairs
    << ",\n  \"equal_labels\": " << r.equal_labels << ",\n  \"unlabelled_pairs\": " << r.unlabelled_pairs
    << ",\n  \"transitions\": " << c.transitions << ",\n  \"episodes\": " << c.episodes
    << ",\n  \"segment_length\": " << training_pairs_.length << ",\n  \"label_window\": ["
    << data_.label_window_start() << ", " << data_.label_window_steps() << "]"
    << ",\n  \"folds\": " << r.folds.size() << ",\n  \"fold_accuracy\": [";
  for (size_t i = 0; i < r.folds.size(); ++i) j << (i ? ", " : "") << json_number(r.folds[i].accuracy);
  j << "],\n  \"fold_judged\": [";
  for (size_t i = 0; i < r.folds.size(); ++i) j << (i ? ", " : "") << r.folds[i].judged;
  j << "],\n  \"fold_seconds\": [";
  for (size_t i = 0; i < r.folds.size(); ++i) j << (i ? ", " : "") << json_number(r.folds[i].seconds);
  j << "],\n  \"heldout_accuracy_mean\": " << json_number(r.accuracy_mean)
    << ",\n  \"heldout_accuracy_std\": " << json_number(r.accuracy_std)
    << ",\n  \"final_steps\": " << r.final_update.steps << ",\n  \"final_epochs\": " << r.final_update.epochs
    << ",\n  \"final_train_accuracy\": " << json_number(r.final_update.accuracy)
    << ",\n  \"final_labelled_loss\": " << json_number(r.final_update.labelled_loss)
    << ",\n  \"final_unlabelled_loss\": " << json_number(r.final_update.unlabelled_loss)
    << ",\n  \"final_confident_fraction\": " << json_number(r.final_update.confident_fraction)
    << ",\n  \"final_seconds\": " << json_number(r.final_seconds)
    << ",\n  \"true_return_agreement\": " << json_number(r.agreement)
    << ",\n  \"agreement_pairs\": " << r.agreement_pairs;
  if (coverage_)
    j << ",\n  \"morse_trainings\": " << r.morse_trainings << ",\n  \"morse_iterations\": " << r.morse.iterations
      << ",\n  \"morse_first_loss\": " << json_number(r.morse.first_loss)
      << ",\n  \"morse_last_loss\": " << json_number(r.morse.last_loss)
      << ",\n  \"morse_uncertainty_labelled\": " << json_number(r.morse.positive_uncertainty)
      << ",\n  \"morse_uncertainty_uniform_actions\": " << json_number(r.morse.negative_uncertainty)
      << ",\n  \"morse_seconds\": " << json_number(r.morse_seconds);
  j
    << ",\n  \"total_seconds\": " << json_number(r.total_seconds) << "\n}\n";
  std::ofstream json(fs::path(dir) / "train_offline.json");
  json << j.str();
  require(json.good(), str("cannot write ", dir, "/train_offline.json"));
}

}  // namespace surf_reward
