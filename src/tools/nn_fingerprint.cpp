// surf_nn_fingerprint: a checksum of the parameters after a few fixed-seed training steps of every network
// shape the project trains (SAC presets, SURF reward step, PEBBLE epoch), fp32 and bf16. A speed change that
// must not alter the numerics is checked by running this before and after it on the same machine: the lines
// must be identical (the sums are of the raw bytes, so "close" does not count).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "surf/nn/precision.h"
#include "surf/reward/reward_update.h"
#include "surf/rl/sac.h"

using namespace surf;

namespace {

const char* kUsage = R"(usage: surf_nn_fingerprint [--quick]

Prints one line per case: name, precision and the FNV-1a 64 checksum of every parameter's bytes after a few
fixed-seed updates (SAC dmc / mw / small / fast presets; a SURF step with the full and the compact unlabelled
path; a PEBBLE epoch). Same build flags, same CPU, same output = same numerics. --quick skips the DMControl
case (the slowest, about 2 s).
)";

uint64_t fnv1a(uint64_t hash, const void* data, size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    hash ^= p[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

constexpr uint64_t kFnvOffset = 14695981039346656037ull;

uint64_t hash_net(uint64_t hash, const nn::Mlp& net) {
  for (const nn::Parameter* p : net.parameters())
    hash = fnv1a(hash, p->value().data(), sizeof(float) * static_cast<size_t>(p->size()));
  return hash;
}

rl::ReplayBuffer random_buffer(int obs_dim, int action_dim, int n, uint64_t seed) {
  rl::ReplayBuffer buffer(obs_dim, action_dim, n);
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXf obs(obs_dim), next(obs_dim), action(action_dim);
    for (int j = 0; j < obs_dim; ++j)
      obs(j) = static_cast<float>(rng.normal()), next(j) = static_cast<float>(rng.normal());
    for (int j = 0; j < action_dim; ++j) action(j) = static_cast<float>(rng.uniform(-1, 1));
    buffer.add(obs, action, static_cast<float>(rng.normal()), next, false, i % 97 == 96);
  }
  return buffer;
}

uint64_t sac_case(rl::SacConfig config, nn::Precision precision, int updates) {
  config.precision = precision;
  const rl::ReplayBuffer buffer = random_buffer(config.obs_dim, config.action_dim, 4000, 3);
  rl::Sac agent(config, 5);
  for (int step = 1; step <= updates; ++step) agent.update(buffer, step);
  uint64_t hash = kFnvOffset;
  for (nn::Mlp* net : {&agent.actor(), &agent.critic1(), &agent.critic2(), &agent.target_critic1(),
                       &agent.target_critic2()})
    hash = hash_net(hash, *net);
  const float log_alpha = agent.log_alpha();
  return fnv1a(hash, &log_alpha, sizeof(log_alpha));
}

void fill_store(reward::PairStore& store, int n, Rng& rng) {
  reward::SegmentPairs pairs(n, store.length(), store.feature_dim());
  for (nn::Matrix* m : {&pairs.first, &pairs.second})
    for (int64_t i = 0; i < m->size(); ++i) m->data()[i] = static_cast<float>(rng.normal());
  std::vector<int> labels;
  for (int i = 0; i < n; ++i) labels.push_back(static_cast<int>(rng.integer(0, 1)));
  if (store.labelled()) {
    store.add(pairs, labels);
  } else {
    store.add(pairs);
  }
}

reward::RewardEnsembleConfig ensemble_config(nn::Precision precision) {
  reward::RewardEnsembleConfig config;
  config.obs_dim = 24;
  config.action_dim = 6;
  config.precision = precision;
  return config;
}

uint64_t hash_ensemble(reward::RewardEnsemble& ensemble) {
  uint64_t hash = kFnvOffset;
  for (int m = 0; m < ensemble.size(); ++m) hash = hash_net(hash, ensemble.member(m));
  return hash;
}

// Three SURF iterations: 100 labelled and 1024 unlabelled pairs, mu 4. `compact` = the skip-unconfident path
// with a low tau, so both its branches (few and many confident pairs) run.
uint64_t surf_case(nn::Precision precision, bool compact) {
  Rng rng(7);
  reward::RewardEnsemble ensemble(ensemble_config(precision), rng);
  reward::PairStore labelled(60, 30, 200, true), unlabelled(60, 30, 2000, false);
  fill_store(labelled, 100, rng);
  fill_store(unlabelled, 1024, rng);
  reward::SurfUpdateConfig config;
  config.iterations = 3;
  config.skip_unconfident_pairs = compact;
  if (compact) config.tau = 0.52;
  reward::surf_update(ensemble, labelled, &unlabelled, config, rng);
  return hash_ensemble(ensemble);
}

uint64_t pebble_case(nn::Precision precision) {
  Rng rng(9);
  reward::RewardEnsemble ensemble(ensemble_config(precision), rng);
  reward::PairStore labelled(50, 30, 400, true);
  fill_store(labelled, 300, rng);
  reward::PebbleUpdateConfig config;
  config.max_epochs = 1;
  config.stop_accuracy = 2.0;
  reward::pebble_update(ensemble, labelled, config, rng);
  return hash_ensemble(ensemble);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else {
      std::fputs(kUsage, !std::strcmp(argv[i], "-h") || !std::strcmp(argv[i], "--help") ? stdout : stderr);
      return !std::strcmp(argv[i], "-h") || !std::strcmp(argv[i], "--help") ? 0 : 2;
    }
  }
  std::vector<nn::Precision> precisions = {nn::Precision::kFp32};
  if (nn::cpu_supports_bf16()) precisions.push_back(nn::Precision::kBf16);
  rl::SacConfig fast = rl::SacConfig::small(24, 6);
  fast.batch_size = 512;  // the experiment's fast preset: 2x256, batch 512
  struct SacCase {
    const char* name;
    rl::SacConfig config;
    int updates;
  };
  std::vector<SacCase> cases = {{"sac/mw", rl::SacConfig::metaworld(39, 4), 6},
                                {"sac/small", rl::SacConfig::small(24, 6), 6},
                                {"sac/fast", fast, 6}};
  if (!quick) cases.insert(cases.begin(), SacCase{"sac/dmc", rl::SacConfig::dmcontrol(24, 6), 3});
  for (nn::Precision p : precisions) {
    const std::string name = nn::to_string(p);
    for (const SacCase& c : cases)
      std::printf("%-18s %-5s %016llx\n", c.name, name.c_str(),
                  static_cast<unsigned long long>(sac_case(c.config, p, c.updates)));
    std::printf("%-18s %-5s %016llx\n", "surf/full", name.c_str(),
                static_cast<unsigned long long>(surf_case(p, false)));
    std::printf("%-18s %-5s %016llx\n", "surf/compact", name.c_str(),
                static_cast<unsigned long long>(surf_case(p, true)));
    std::printf("%-18s %-5s %016llx\n", "pebble/epoch", name.c_str(),
                static_cast<unsigned long long>(pebble_case(p)));
  }
  return 0;
}
