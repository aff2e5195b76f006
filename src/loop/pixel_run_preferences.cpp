// PEBBLE and SURF from pixels inside a PixelRun (docs/pixels.md): the reward model on the 3-frame stack and the
// action, uniform queries among the latest feedback.pool episodes answered by the perfect teacher (or by the
// labeller set on the run: a human or outside teacher through agent_node), PEBBLE-pixel's
// training passes or SURF-pixel's semi-supervised iterations (with its unlabelled pool), and the relabel of the
// frame replay; with their checkpoint fields.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "loop/pixel_run.h"
#include "surf/common/check.h"
#include "surf/loop/algorithm_configs.h"
#include "surf/nn/precision.h"

namespace surf {

void PixelRun::enable_preferences(const ExperimentConfig& c, uint64_t model_seed, uint64_t query_seed) {
  reward::PixelRewardConfig m;
  m.encoder = agent_.config().encoder;  // the same input as the agent's: the stack before the action
  m.encoder.filters = c.pixels.filters;
  m.action_dim = env_.action_dim();
  m.members = c.reward.ensemble;
  m.hidden = c.reward.hidden;
  m.lr = static_cast<float>(c.reward.lr);
  m.pass_pairs = c.pixels.reward_pass_pairs;
  m.precision = nn::parse_precision(c.pixels.reward_precision);  // fp32 | bf16 (validate_pixel_settings)
  model_ = std::make_unique<reward::PixelRewardModel>(m, model_seed);
  query_.label_steps = c.feedback.segment;
  query_.shift = 0;  // PEBBLE-pixel's time_shift
  query_.recent_episodes = c.feedback.pool;
  query_rng_ = Rng(query_seed);
  max_passes_ = c.reward.pebble_epochs;
  reward_batch_ = c.reward.batch;
  feedback_budget_ = c.feedback.budget;
  hybrid_replay_ = c.qpa.hybrid_replay;
  omega_ = c.qpa.omega;
  hybrid_episodes_ = c.feedback.pool;
  crops_ = c.qpa.augmentation;  // a PEBBLE-pixel base only (validate_pixel_settings)
  crop_config_.segment_length = query_.stored_steps();
  crop_config_.window_start = 0;
  crop_config_.window_steps = query_.label_steps;
  crop_config_.crops = c.qpa.crops;
  if (crops_) crop_config_.validate();
  surf_ = c.method == "surf";
  if (!surf_) return make_teacher(c);
  query_.shift = c.surf.window;  // w (time_shift): stored segments of H + 2w steps
  surf_spec_.reward_update = c.reward.surf_update;
  surf_spec_.batch = c.reward.batch;
  surf_spec_.unlabelled_batch = static_cast<int>(std::lround(c.surf.mu * c.reward.batch));
  surf_spec_.crop = c.surf.crop;
  surf_spec_.tau = c.surf.threshold;
  surf_spec_.lambda = c.surf.lambda;
  surf_spec_.ssl = c.surf.ssl;
  surf_spec_.tda = c.surf.tda;
  surf_spec_.validate(query_);
  unlabelled_ratio_ = c.surf.ssl ? c.surf.unlabelled_ratio : 0;
  labelled_capacity_ = c.pixels.labelled_capacity;
  unlabelled_capacity_ = c.pixels.unlabelled_capacity;
  make_teacher(c);
}

void PixelRun::make_teacher(const ExperimentConfig& c) {
  if (c.feedback.teacher == "oracle") return;  // label_pixel_pairs, the unchanged path
  SegmentGeometry segment;
  segment.label_steps = query_.label_steps;
  segment.margin = query_.shift;
  // The thresholds' margin: mean return * H / episode length, both in agent steps.
  teacher_ = std::make_unique<PixelScriptedTeacher>(teacher_config(c, segment, env_.episode_length()), c.seed);
}

namespace {

// S's circular buffers: once full, each new pair replaces the oldest (here: the oldest are dropped).
void keep_latest(std::vector<PixelPair>& pairs, int64_t capacity) {
  if (static_cast<int64_t>(pairs.size()) > capacity)
    pairs.erase(pairs.begin(), pairs.end() - static_cast<std::ptrdiff_t>(capacity));
}

// A pair's two segments in pixel.ckpt (and its label, for the labelled pairs).
void write_pair(nn::BinaryWriter& out, const PixelPair& p, bool with_label) {
  out.u64("first.episode", p.first.episode_id);
  out.i64("first.start", p.first.start);
  out.u64("second.episode", p.second.episode_id);
  out.i64("second.start", p.second.start);
  if (with_label) out.i64("label", p.label);
}

void read_pair(nn::BinaryReader& in, PixelPair& p, bool with_label) {
  p.first.episode_id = in.u64("first.episode");
  p.first.start = static_cast<int>(in.i64("first.start"));
  p.second.episode_id = in.u64("second.episode");
  p.second.start = static_cast<int>(in.i64("second.start"));
  if (with_label) p.label = static_cast<int>(in.i64("label"));
}

}  // namespace

int PixelRun::label_with_labeller(std::vector<PixelPair>& asked, int budget_left) {
  PixelLabelRequest request;
  request.round = rounds_;
  request.budget_left = budget_left;
  request.replay = &replay_;
  request.spec = &query_;
  request.pairs = &asked;
  return apply_labels(asked, labeller_(request));
}

int PixelRun::apply_labels(std::vector<PixelPair>& asked, const std::vector<int>& labels) {
  if (labels.size() != asked.size())
    throw std::runtime_error(str("pixel session ", rounds_, ": the teacher answered ", labels.size(), " of ",
                                 asked.size(), " queries"));
  std::vector<PixelPair> oracle = asked;
  label_pixel_pairs(replay_, query_, oracle);
  int agree = 0;
  for (size_t i = 0; i < asked.size(); ++i) {
    const int y = labels[i];
    if (y != 0 && y != 1 && y != kPixelNoLabel)
      throw std::runtime_error(str("pixel session ", rounds_, ": label ", y, " for query ", i,
                                   " (0, 1 or no label)"));
    asked[i].label = y;
    agree += y == oracle[i].label ? 1 : 0;
  }
  return agree;
}

FeedbackRoundStats PixelRun::feedback_round(int queries, double& training_seconds,
                                            const std::vector<double>& recent_true_returns) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<PixelPair> asked = sample_pixel_pairs(replay_, queries, query_, query_rng_);
  int labelled = queries, agree = queries;  // the perfect teacher labels every pair by the true return
  if (labeller_ || teacher_) {
    agree = labeller_ ? label_with_labeller(asked, feedback_budget_ - feedback_total_ - queries)
                      : apply_labels(asked, teacher_->label(replay_, query_, asked, recent_true_returns, rounds_));
    // Only pairs with a label are trained on; the rest count against the budget (total feedback = asked).
    asked.erase(std::remove_if(asked.begin(), asked.end(), [](const PixelPair& p) { return p.label < 0; }),
                asked.end());
    labelled = static_cast<int>(asked.size());
  } else {
    label_pixel_pairs(replay_, query_, asked);
  }
  labelled_.insert(labelled_.end(), asked.begin(), asked.end());
  feedback_total_ += queries;
  labelled_feedback_ += labelled;
  FeedbackRoundStats r;
  const auto train_start = std::chrono::steady_clock::now();
  if (surf_) {
    r = train_surf_round(queries);
  } else if (!labelled_.empty()) {  // (every answer so far a skip: nothing to train on yet)
    const PebblePixelStats trained =
        train_pebble_pixel(*model_, replay_, query_, labelled_, max_passes_, reward_batch_, 0.97, query_rng_,
                           crops_ ? &crop_config_ : nullptr);
    r.update.epochs = trained.passes;
    r.update.steps = static_cast<int64_t>(trained.passes) *
                     ((static_cast<int64_t>(labelled_.size()) + reward_batch_ - 1) / reward_batch_) *
                     model_->config().members;
    r.update.accuracy = trained.accuracy;
    r.update.labelled_loss = trained.loss;
  }
  training_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - train_start).count();
  relabel_with_pixel_model(*model_, replay_);
  model_->release_workspaces();  // idle until the next session: give its activations back
  r.round = rounds_++;
  r.asked = queries;
  r.labelled = labelled;
  r.total_feedback = total_feedback();
  r.labelled_feedback = labelled_feedback();
  // Agreement with the true-return order among the stored labels (1 for the perfect teacher).
  r.teacher_agreement = labelled > 0 ? static_cast<double>(agree) / labelled : 0.0;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

FeedbackRoundStats PixelRun::train_surf_round(int queries) {
  keep_latest(labelled_, labelled_capacity_);
  if (unlabelled_ratio_ > 0) {  // S: reward_batch * inv_label_ratio new pairs per session, sampled as the queries
    const std::vector<PixelPair> pool =
        sample_pixel_pairs(replay_, queries * unlabelled_ratio_, query_, query_rng_);
    unlabelled_.insert(unlabelled_.end(), pool.begin(), pool.end());
    keep_latest(unlabelled_, unlabelled_capacity_);
  }
  FeedbackRoundStats r;
  r.unlabelled_pairs = static_cast<int>(unlabelled_.size());
  if (labelled_.empty()) return r;  // every answer so far a skip: nothing to train on yet
  const PixelSurfStats trained = train_surf_pixel(*model_, replay_, query_, labelled_, unlabelled_, surf_spec_,
                                                  query_rng_);
  r.update.epochs = surf_spec_.reward_update;
  r.update.steps = trained.iterations * model_->config().members;
  r.update.accuracy = trained.accuracy;
  r.update.labelled_loss = trained.labelled_loss;
  r.update.unlabelled_loss = trained.unlabelled_loss;
  r.update.confident_fraction =
      trained.unlabelled_seen > 0 ? static_cast<double>(trained.confident) / trained.unlabelled_seen : 0.0;
  return r;
}

void PixelRun::save_preferences(nn::BinaryWriter& out, const std::string& prefix) const {
  out.u32("has_model", model_ ? 1 : 0);
  if (!model_) return;
  model_->save(prefix + "reward.ckpt");
  out.i64("rounds", rounds_);
  out.u64("pairs", labelled_.size());
  for (const PixelPair& p : labelled_) write_pair(out, p, /*with_label=*/true);
  std::ostringstream rng;
  Rng copy = query_rng_;
  rng << copy.engine();
  out.text("query_rng", rng.str());
  if (surf_) {
    out.i64("feedback_total", feedback_total_);
    out.u64("unlabelled", unlabelled_.size());
    for (const PixelPair& p : unlabelled_) write_pair(out, p, /*with_label=*/false);
  }
  // Version 2: with skipped answers, neither count follows from the stored pairs.
  if (!surf_) out.i64("feedback_total", feedback_total_);
  out.i64("labelled_feedback", labelled_feedback_);
}

void PixelRun::load_preferences(nn::BinaryReader& in, const std::string& prefix) {
  const bool has_model = in.u32("has_model") != 0;
  require(has_model == (model_ != nullptr),
          str("checkpoint ", prefix, "pixel.ckpt: pixel reward model ", has_model ? "present" : "missing"));
  if (!model_) return;
  const int rounds = static_cast<int>(in.i64("rounds"));
  std::vector<PixelPair> pairs(in.u64("pairs"));
  for (PixelPair& p : pairs) read_pair(in, p, /*with_label=*/true);
  std::istringstream rng(in.text("query_rng"));
  std::mt19937_64 engine;
  rng >> engine;
  if (rng.fail()) throw std::runtime_error(str("checkpoint ", prefix, "pixel.ckpt: unreadable query RNG"));
  int feedback_total = static_cast<int>(pairs.size());
  std::vector<PixelPair> pool;
  if (surf_) {
    feedback_total = static_cast<int>(in.i64("feedback_total"));
    pool.resize(in.u64("unlabelled"));
    for (PixelPair& p : pool) read_pair(in, p, /*with_label=*/false);
  }
  int labelled_feedback = feedback_total;  // version 1: the perfect teacher only, every query labelled
  if (in.kind_version() >= 2) {
    if (!surf_) feedback_total = static_cast<int>(in.i64("feedback_total"));
    labelled_feedback = static_cast<int>(in.i64("labelled_feedback"));
  }
  model_->load(prefix + "reward.ckpt");
  labelled_feedback_ = labelled_feedback;
  rounds_ = rounds;
  labelled_ = std::move(pairs);
  unlabelled_ = std::move(pool);
  feedback_total_ = feedback_total;
  query_rng_.engine() = engine;
}

}  // namespace surf
