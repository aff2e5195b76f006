// PPE's Morse network between processes (docs/ppe.md "Through the ROS graph"): a snapshot reads back into the
// same network bit for bit, every kind of malformed snapshot is refused with its reason, and the agent's inbox
// installs a network only with the reward model of its round and survives a checkpoint.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "surf/common/fnv1a.h"
#include "surf/loop/coverage_snapshot.h"
#include "surf/nn/serialize.h"

namespace surf {
namespace {

reward::MorseConfig small_config() {
  reward::MorseConfig c;
  c.obs_dim = 3;
  c.action_dim = 2;
  c.hidden = {16, 12};
  c.batch_size = 8;
  c.precision = nn::Precision::kFp32;
  return c;
}

std::string bytes_of(const reward::MorseNetwork& net) {
  nn::BinaryWriter out;
  net.write(out);
  return out.payload();
}

reward::MorseNetwork trained(int iterations, uint64_t seed) {
  Rng init(seed), train(seed + 1);
  reward::MorseNetwork net(small_config(), init);
  nn::Matrix features(20, 5);
  for (int i = 0; i < features.size(); ++i) features.data()[i] = static_cast<float>(train.uniform(-1.0, 1.0));
  net.train(features, iterations, train);
  return net;
}

constexpr uint32_t kRounds = 4;
const std::string kRewardBytes = "the reward model's checkpoint bytes";

std::string refusal(const CoverageSnapshot& s, const reward::MorseNetwork& like) {
  try {
    read_coverage_snapshot(s, like, "walker-walk", kRounds);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "accepted";
}

void rechecksum(CoverageSnapshot& s) { s.checksum = fnv1a(s.payload.data(), s.payload.size()); }

TEST(CoverageSnapshot, ReadsBackTheSameNetworkBitForBit) {
  reward::MorseNetwork net = trained(5, 3);
  const CoverageSnapshot s = make_coverage_snapshot(net, 2, 2000, "walker-walk", kRewardBytes);
  EXPECT_EQ(s.model_version, 2u);
  EXPECT_EQ(s.feedback_round, 1u);
  EXPECT_EQ(s.iterations, 5);
  EXPECT_EQ(s.obs_dim, 3u);
  EXPECT_EQ(s.action_dim, 2u);
  EXPECT_EQ(s.reward_model_checksum, reward_model_checksum(kRewardBytes));
  reward::MorseNetwork like = trained(0, 11);  // another initialisation, untrained
  const std::string like_before = bytes_of(like);
  const auto read = read_coverage_snapshot(s, like, "walker-walk", kRounds);
  EXPECT_EQ(bytes_of(*read), bytes_of(net));
  EXPECT_EQ(bytes_of(like), like_before);
  nn::Matrix rows(4, 5);
  rows.setConstant(0.25f);
  const Eigen::VectorXf a = net.uncertainty(rows), b = read->uncertainty(rows);
  EXPECT_EQ(a, b);
  EXPECT_THROW(make_coverage_snapshot(net, 0, 0, "walker-walk", kRewardBytes), std::invalid_argument);
}

TEST(CoverageSnapshot, MalformedSnapshotsAreRefusedWithTheirReason) {
  const reward::MorseNetwork net = trained(3, 5);
  const reward::MorseNetwork like = trained(0, 6);
  const CoverageSnapshot good = make_coverage_snapshot(net, 1, 1000, "walker-walk", kRewardBytes);
  ASSERT_EQ(refusal(good, like), "accepted");
  struct Case {
    const char* name;
    void (*damage)(CoverageSnapshot&);
    const char* reason;
  };
  const Case cases[] = {
      {"format", [](CoverageSnapshot& s) { s.format = "surf_core/reward_ensemble"; }, "format"},
      {"task", [](CoverageSnapshot& s) { s.task = "cheetah-run"; }, "trained on cheetah-run"},
      {"obs dim", [](CoverageSnapshot& s) { s.obs_dim = 24; }, "dims 24/2"},
      {"action dim", [](CoverageSnapshot& s) { s.action_dim = 6; }, "dims 3/6"},
      {"version 0", [](CoverageSnapshot& s) { s.model_version = 0; }, "version outside the run's 1..4"},
      {"version past the rounds", [](CoverageSnapshot& s) { s.model_version = s.feedback_round = 7; },
       "version outside"},
      {"round", [](CoverageSnapshot& s) { s.feedback_round = 3; }, "feedback round 3, expected 0"},
      {"negative iterations", [](CoverageSnapshot& s) { s.iterations = -1; }, "negative iteration"},
      {"flipped byte", [](CoverageSnapshot& s) { s.payload[s.payload.size() / 2] ^= 0x40; }, "damaged"},
      {"empty payload", [](CoverageSnapshot& s) { s.payload.clear(); }, "damaged"},
      {"truncated", [](CoverageSnapshot& s) { s.payload.resize(s.payload.size() - 9); rechecksum(s); },
       "truncated"},
      {"trailing bytes", [](CoverageSnapshot& s) { s.payload += "xyz"; rechecksum(s); }, "trailing"},
      {"stated iterations", [](CoverageSnapshot& s) { s.iterations = 4; }, "payload holds 3 iterations"},
  };
  for (const Case& c : cases) {
    CoverageSnapshot bad = good;
    c.damage(bad);
    const std::string why = refusal(bad, like);
    EXPECT_NE(why.find(c.reason), std::string::npos) << c.name << ": " << why;
    EXPECT_EQ(why.rfind("coverage model ", 0), 0u) << c.name << ": " << why;
  }
  // A network of another architecture (its payload intact) does not parse into this one.
  reward::MorseConfig wider = small_config();
  wider.hidden = {16, 16};
  Rng init(1);
  const reward::MorseNetwork other(wider, init);
  const std::string why = refusal(make_coverage_snapshot(other, 1, 1000, "walker-walk", kRewardBytes), like);
  EXPECT_NE(why, "accepted");
  EXPECT_EQ(why.rfind("coverage model 1: ", 0), 0u) << why;
}

TEST(CoverageInbox, InstallsANetworkOnlyWithTheRewardModelOfItsRound) {
  CoverageInbox inbox(small_config(), "walker-walk", kRounds);
  EXPECT_EQ(inbox.installed_version(), 0u);
  EXPECT_FALSE(inbox.current().trained());
  const uint64_t reward1 = reward_model_checksum(kRewardBytes), reward2 = reward_model_checksum("model 2");
  const reward::MorseNetwork net1 = trained(3, 7), net2 = trained(6, 8), foreign = trained(2, 9);
  std::string why;
  EXPECT_FALSE(inbox.install(1, reward1, &why));  // nothing received yet: the caller waits
  EXPECT_EQ(why, "");

  // A malformed one is refused and not kept; a network of another learner's model 1 is kept but never installed
  // with this reward model.
  CoverageSnapshot damaged = make_coverage_snapshot(net1, 1, 1000, "walker-walk", kRewardBytes);
  damaged.payload[10] ^= 1;
  EXPECT_NE(inbox.receive(damaged).find("damaged"), std::string::npos);
  EXPECT_EQ(inbox.kept(), 0u);
  CoverageSnapshot version0 = make_coverage_snapshot(net1, 1, 1000, "walker-walk", kRewardBytes);
  version0.model_version = 0;
  EXPECT_NE(inbox.receive(version0).find("version outside"), std::string::npos);
  EXPECT_EQ(inbox.kept(), 0u);
  EXPECT_EQ(inbox.receive(make_coverage_snapshot(foreign, 1, 1000, "walker-walk", "another model")), "");
  EXPECT_EQ(inbox.receive(make_coverage_snapshot(net1, 1, 1000, "walker-walk", kRewardBytes)), "");
  // Round 2's arrives before its reward model: kept for later.
  EXPECT_EQ(inbox.receive(make_coverage_snapshot(net2, 2, 2000, "walker-walk", "model 2")), "");
  EXPECT_EQ(inbox.kept(), 3u);
  ASSERT_TRUE(inbox.install(1, reward1, &why));
  EXPECT_NE(why.find("belongs to another reward model"), std::string::npos) << why;
  EXPECT_EQ(inbox.installed_version(), 1u);
  EXPECT_EQ(bytes_of(inbox.current()), bytes_of(net1));
  EXPECT_EQ(inbox.kept(), 1u);
  EXPECT_TRUE(inbox.install(1, reward1, &why));  // already current

  // The latest republished (a restarted learner) is skipped, not refused.
  EXPECT_EQ(inbox.receive(make_coverage_snapshot(net1, 1, 1000, "walker-walk", kRewardBytes)), "");
  EXPECT_EQ(inbox.kept(), 1u);

  // Checkpoint: the current network and its pairing come back; a damaged file changes nothing.
  const std::string path = testing::TempDir() + "coverage_inbox_test.ckpt";
  inbox.save(path);
  ASSERT_TRUE(inbox.install(2, reward2, &why));
  EXPECT_EQ(bytes_of(inbox.current()), bytes_of(net2));
  CoverageInbox resumed(small_config(), "walker-walk", kRounds);
  resumed.load(path);
  EXPECT_EQ(resumed.installed_version(), 1u);
  EXPECT_EQ(bytes_of(resumed.current()), bytes_of(net1));
  EXPECT_TRUE(resumed.install(1, reward1, &why));
  EXPECT_FALSE(resumed.install(1, reward2, &why));  // version 1 of another reward model: not this one

  std::string data;
  {
    FILE* f = std::fopen(path.c_str(), "rb");
    ASSERT_NE(f, nullptr);
    for (int c; (c = std::fgetc(f)) != EOF;) data.push_back(static_cast<char>(c));
    std::fclose(f);
  }
  data[data.size() - 5] ^= 0x10;
  {
    FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(data.data(), 1, data.size(), f);
    std::fclose(f);
  }
  EXPECT_THROW(inbox.load(path), std::runtime_error);
  EXPECT_EQ(inbox.installed_version(), 2u);
  EXPECT_EQ(bytes_of(inbox.current()), bytes_of(net2));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace surf
