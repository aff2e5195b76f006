#include "surf/loop/coverage_snapshot.h"

#include <stdexcept>

#include "surf/common/check.h"
#include "surf/common/fnv1a.h"
#include "surf/nn/serialize.h"

namespace surf {
namespace {
constexpr uint32_t kInboxFileVersion = 1;

uint64_t checksum_of(const std::string& bytes) { return fnv1a(bytes.data(), bytes.size()); }
}  // namespace

uint64_t reward_model_checksum(const std::string& reward_model_bytes) { return checksum_of(reward_model_bytes); }

CoverageSnapshot make_coverage_snapshot(const reward::MorseNetwork& net, uint32_t model_version, uint64_t step,
                                        const std::string& task, const std::string& reward_model_bytes) {
  require(model_version >= 1, "make_coverage_snapshot: model version 0 has no coverage model");
  CoverageSnapshot s;
  s.model_version = model_version;
  s.feedback_round = model_version - 1;
  s.step = step;
  s.task = task;
  s.obs_dim = static_cast<uint32_t>(net.config().obs_dim);
  s.action_dim = static_cast<uint32_t>(net.config().action_dim);
  s.iterations = net.iterations_trained();
  s.reward_model_checksum = checksum_of(reward_model_bytes);
  s.format = kCoverageFormat;
  nn::BinaryWriter out;
  net.write(out);
  s.payload = out.payload();
  s.checksum = checksum_of(s.payload);
  return s;
}

std::unique_ptr<reward::MorseNetwork> read_coverage_snapshot(const CoverageSnapshot& s,
                                                             const reward::MorseNetwork& like,
                                                             const std::string& task, uint32_t max_version) {
  const std::string what = str("coverage model ", s.model_version, ": ");
  require(s.format == kCoverageFormat, str(what, "format '", s.format, "', expected '", kCoverageFormat, "'"));
  require(s.task == task, str(what, "trained on ", s.task, ", not ", task));
  require(int64_t(s.obs_dim) == like.config().obs_dim && int64_t(s.action_dim) == like.config().action_dim,
          str(what, "obs/action dims ", s.obs_dim, "/", s.action_dim, ", expected ", like.config().obs_dim, "/",
              like.config().action_dim));
  require(s.model_version >= 1 && s.model_version <= max_version,
          str(what, "version outside the run's 1..", max_version, " (one per feedback round)"));
  require(s.feedback_round + 1 == s.model_version,
          str(what, "feedback round ", s.feedback_round, ", expected ", s.model_version - 1));
  require(s.iterations >= 0, str(what, "negative iteration count ", s.iterations));
  require(checksum_of(s.payload) == s.checksum,
          str(what, "payload of ", s.payload.size(), " bytes does not match its checksum (damaged)"));
  auto net = std::make_unique<reward::MorseNetwork>(like);
  try {
    nn::BinaryReader in(s.payload, "coverage model payload");
    net->read(in);
    in.expect_end();
  } catch (const std::exception& e) {
    throw std::invalid_argument(what + e.what());
  }
  require(net->iterations_trained() == s.iterations,
          str(what, "payload holds ", net->iterations_trained(), " iterations, the message says ", s.iterations));
  return net;
}

CoverageInbox::CoverageInbox(const reward::MorseConfig& config, std::string task, uint32_t max_version)
    : task_(std::move(task)), max_version_(max_version) {
  Rng unused(0);  // replaced by the learner's network at the first install (untrained, EXT never uses it)
  current_ = std::make_unique<reward::MorseNetwork>(config, unused);
}

std::string CoverageInbox::receive(const CoverageSnapshot& s) {
  // Not newer: a republished latest (version 0 never has a network: refused below).
  if (s.model_version != 0 && s.model_version <= installed_version_) return "";
  if (kept_.size() >= kMaxKept)
    return str("coverage model ", s.model_version, ": ", kMaxKept, " models already wait for their reward model");
  try {
    auto net = read_coverage_snapshot(s, *current_, task_, max_version_);
    kept_.emplace(s.model_version, Kept{s.reward_model_checksum, std::move(net)});
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

bool CoverageInbox::install(uint32_t version, uint64_t reward_checksum, std::string* why) {
  if (version == installed_version_ && reward_checksum == installed_checksum_) return true;
  std::string refused;
  bool found = false;
  const auto [first, last] = kept_.equal_range(version);
  for (auto it = first; it != last; ++it) {
    if (it->second.reward_checksum != reward_checksum) {
      refused = str("coverage model ", version, " belongs to another reward model than the one installed (checksum ",
                    it->second.reward_checksum, ", installed ", reward_checksum, ")");
    } else if (!found) {
      current_ = std::move(it->second.net);
      found = true;
    }
  }
  kept_.erase(first, last);
  if (why) *why = refused;
  if (!found) return false;
  installed_version_ = version;
  installed_checksum_ = reward_checksum;
  // Older ones can never be installed any more.
  kept_.erase(kept_.begin(), kept_.upper_bound(version));
  return true;
}

void CoverageInbox::save(const std::string& path) const {
  nn::BinaryWriter out;
  out.u32("model_version", installed_version_);
  out.u64("reward_model_checksum", installed_checksum_);
  current_->write(out);
  out.save(path, "coverage_inbox", kInboxFileVersion);
}

void CoverageInbox::load(const std::string& path) {
  nn::BinaryReader in(path, "coverage_inbox", kInboxFileVersion);
  const uint32_t version = in.u32("model_version");
  const uint64_t checksum = in.u64("reward_model_checksum");
  auto net = std::make_unique<reward::MorseNetwork>(*current_);
  net->read(in);
  in.expect_end();
  current_ = std::move(net);
  installed_version_ = version;
  installed_checksum_ = checksum;
  kept_.clear();
}

}  // namespace surf
