// Seeded malformed input for the ROS-free validation of what reward_node, train_offline and agent_node receive:
// transitions (AddTransitions, bags), labels (SubmitLabels), round requests (RunFeedbackRound), queries (bags)
// and reward-model snapshots (RewardModel, RunFeedbackRound answers). Thousands of requests, each with one to
// three defects: every one is refused with a reason (never a crash, never accepted), and a valid request built
// the same way is accepted, so the generators really produce what the checks look at.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/loop/experiment_config.h"
#include "surf/loop/preference_learner.h"
#include "surf/reward/episode_store.h"
#include "surf_reward/message_conversion.h"

namespace surf_reward {
namespace {

constexpr int kObs = 24, kAction = 6;  // walker
constexpr int kRequests = 3000;
const float kNaN = std::numeric_limits<float>::quiet_NaN(), kInf = std::numeric_limits<float>::infinity();

float bad_float(surf::Rng& rng) {
  const float values[] = {kNaN, kInf, -kInf};
  return values[rng.integer(0, 2)];
}

size_t bad_size(size_t good, surf::Rng& rng) {
  const size_t choices[] = {0, good - 1, good + 1, 2 * good, size_t(1) << 20};
  return choices[rng.integer(0, 4)];
}

surf_msgs::Transition valid_transition(surf::Rng& rng) {
  surf_msgs::Transition t;
  t.step = uint64_t(rng.integer(0, 1 << 20));
  for (int i = 0; i < kObs; ++i) t.obs.push_back(float(rng.normal()));
  for (int i = 0; i < kObs; ++i) t.next_obs.push_back(float(rng.normal()));
  for (int i = 0; i < kAction; ++i) t.action.push_back(float(rng.uniform(-1.0, 1.0)));
  t.true_reward = rng.uniform(0.0, 1.0);
  t.model_reward = float(rng.uniform(-1.0, 1.0));
  t.done = rng.integer(0, 1) == 1;
  t.time_limit = t.done && rng.integer(0, 1) == 1;
  if (rng.integer(0, 1) == 1) {
    t.state.task = "walker-walk";
    t.state.qpos.assign(9, 0.25);
    t.state.qvel.assign(9, -0.5);
  }
  return t;
}

// One defect of a transition, chosen by the generator; returns a word naming it.
std::string damage_transition(surf_msgs::Transition& t, surf::Rng& rng) {
  switch (rng.integer(0, 9)) {
    case 0: t.obs.resize(bad_size(kObs, rng), 0.0f); return "obs size";
    case 1: t.next_obs.resize(bad_size(kObs, rng), 0.0f); return "next_obs size";
    case 2: t.action.resize(bad_size(kAction, rng), 0.0f); return "action size";
    case 3: t.obs[size_t(rng.integer(0, kObs - 1))] = bad_float(rng); return "obs NaN/Inf";
    case 4: t.next_obs[size_t(rng.integer(0, kObs - 1))] = bad_float(rng); return "next_obs NaN/Inf";
    case 5: {
      const float beyond = float(rng.uniform(1.01, 1e30)) * (rng.integer(0, 1) ? 1.0f : -1.0f);
      t.action[size_t(rng.integer(0, kAction - 1))] = rng.integer(0, 1) ? bad_float(rng) : beyond;
      return "action NaN/Inf or outside [-1, 1]";
    }
    case 6:
      if (rng.integer(0, 1)) {
        t.true_reward = double(bad_float(rng));
      } else {
        t.model_reward = bad_float(rng);
      }
      return "reward";
    case 7: t.time_limit = true; t.done = false; return "time_limit without done";
    case 8:
      t.state.qvel.assign(9, 0.0);
      t.state.qvel[size_t(rng.integer(0, 8))] = double(bad_float(rng));
      return "state NaN/Inf";
    default: t.state.qpos.assign(kMaxStateValues + 1 + size_t(rng.integer(0, 1000)), 0.0); return "huge state";
  }
}

TEST(InputFuzz, MalformedTransitionsAreRefusedWithAReason) {
  surf::Rng rng(101);
  int refused = 0;
  for (int k = 0; k < kRequests; ++k) {
    surf_msgs::Transition t = valid_transition(rng);
    ASSERT_NO_THROW(validate_transition(t, kObs, kAction)) << "request " << k << " before damage";
    std::string defects;
    for (int d = int(rng.integer(1, 3)); d > 0; --d) defects += damage_transition(t, rng) + "; ";
    try {
      validate_transition(t, kObs, kAction);
      ADD_FAILURE() << "request " << k << " accepted with " << defects;
    } catch (const std::invalid_argument& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("transition of step " + std::to_string(t.step)), std::string::npos)
          << defects << ": " << e.what();
    }
  }
  EXPECT_EQ(refused, kRequests);
}

TEST(InputFuzz, EveryUndefinedChoiceOrTeacherKindAndOverlongIdIsRefused) {
  int defined = 0, refused = 0;
  for (int choice = 0; choice < 256; ++choice) {
    for (int kind = 0; kind < 256; ++kind) {
      surf_msgs::PreferenceLabel label;
      label.choice = uint8_t(choice);
      label.teacher_kind = uint8_t(kind);
      label.teacher_id = "oracle";
      const std::string why = label_field_error(label);
      const bool ok = choice <= surf_msgs::PreferenceLabel::SKIP && kind <= surf_msgs::PreferenceLabel::TEACHER_EXTERNAL;
      EXPECT_EQ(why.empty(), ok) << choice << "/" << kind << ": " << why;
      (ok ? defined : refused) += 1;
      if (choice <= 3) EXPECT_NO_THROW(from_choice(uint8_t(choice)));
      else EXPECT_THROW(from_choice(uint8_t(choice)), std::invalid_argument);
    }
  }
  EXPECT_EQ(defined, 4 * 3);  // FIRST..SKIP x SCRIPTED..EXTERNAL
  surf::Rng rng(102);
  for (int k = 0; k < 200; ++k) {
    surf_msgs::PreferenceLabel label;
    label.teacher_id.assign(size_t(rng.integer(0, 4096)), 'x');
    EXPECT_EQ(label_field_error(label).empty(), label.teacher_id.size() <= kMaxTeacherIdLength);
  }
  EXPECT_EQ(refused, 256 * 256 - 12);
}

TEST(InputFuzz, MalformedRoundRequestsAreRefusedWithAReason) {
  surf::Rng rng(103);
  for (int k = 0; k < kRequests; ++k) {
    surf_msgs::RunFeedbackRound::Request req;
    req.step = uint64_t(rng.integer(0, 1 << 30));
    req.max_queries = uint32_t(rng.integer(0, 1 << 20));
    req.recent_true_returns.resize(size_t(rng.integer(0, 10)));
    for (double& r : req.recent_true_returns) r = rng.uniform(0.0, 1000.0);
    ASSERT_EQ(round_request_error(req), "");
    if (rng.integer(0, 1) == 0 && !req.recent_true_returns.empty()) {
      req.recent_true_returns[size_t(rng.integer(0, int64_t(req.recent_true_returns.size()) - 1))] = double(bad_float(rng));
    } else {
      req.recent_true_returns.resize(kMaxRecentReturns + 1 + size_t(rng.integer(0, 1 << 16)), 1.0);
    }
    EXPECT_NE(round_request_error(req), "") << "request " << k;
  }
}

surf::reward::SegmentPairs some_pairs(int n, int length) {
  surf::reward::EpisodeStore store(kObs, kAction);
  surf::Rng rng(7);
  for (int e = 0; e < 3; ++e)
    for (int t = 0; t < 40; ++t)
      store.add(Eigen::VectorXf::Constant(kObs, float(e + t)), Eigen::VectorXf::Constant(kAction, 0.5f), float(t),
                t == 39);
  return store.sample_pairs(n, length, rng);
}

TEST(InputFuzz, MalformedQueriesAreRefusedBeforeAnythingIsAllocated) {
  const surf::reward::SegmentPairs pairs = some_pairs(4, 10);
  std::vector<surf_msgs::SegmentPairQuery> valid;
  for (int i = 0; i < pairs.size(); ++i) {
    valid.push_back(to_query_msg(pairs, i, kObs, true));
    valid.back().query_id = uint64_t(i + 1);
  }
  ASSERT_NO_THROW(from_query_msgs(valid));
  surf::Rng rng(104);
  for (int k = 0; k < kRequests; ++k) {
    std::vector<surf_msgs::SegmentPairQuery> queries = valid;
    surf_msgs::SegmentPairQuery& q = queries[size_t(rng.integer(0, 3))];
    surf_msgs::Segment& s = rng.integer(0, 1) ? q.first : q.second;
    std::string defect;
    switch (rng.integer(0, 7)) {
      case 0: s.steps = rng.integer(0, 1) ? 0u : uint32_t(rng.integer(11, (int64_t(1) << 32) - 1)); defect = "steps"; break;
      case 1: s.obs_dim = uint32_t(rng.integer(0, int64_t(1) << 31)); defect = "obs_dim"; if (s.obs_dim == kObs) s.obs_dim = 0; break;
      case 2: s.action_dim = kAction + uint32_t(rng.integer(1, 1000)); defect = "action_dim"; break;
      case 3: s.obs.resize(bad_size(s.obs.size(), rng)); defect = "obs size"; break;
      case 4: s.action.resize(bad_size(s.action.size(), rng)); defect = "action size"; break;
      case 5: s.true_reward.resize(rng.integer(0, 1) ? 0 : bad_size(10, rng)); defect = "true rewards"; break;
      case 6: s.obs[size_t(rng.integer(0, int64_t(s.obs.size()) - 1))] = bad_float(rng); defect = "obs NaN/Inf"; break;
      default:
        s.steps = 1u << 30;  // a huge claimed shape over small arrays: must not allocate it
        s.obs_dim = 1u << 20;
        defect = "huge shape";
    }
    EXPECT_THROW(from_query_msgs(queries), std::invalid_argument) << "request " << k << ": " << defect;
  }
}

TEST(InputFuzz, DamagedModelSnapshotsAreRefusedAndTheModelKept) {
  const surf::ExperimentConfig config = surf::load_experiment_config(SURF_CONFIG_DEFAULT, "smoke", {"precision=fp32"});
  const auto ensemble_config = surf::reward_ensemble_config(config, kObs, kAction);
  surf::Rng a_rng(1), b_rng(2);
  surf::reward::RewardEnsemble sent(ensemble_config, a_rng), held(ensemble_config, b_rng);
  const surf_msgs::RewardModel intact = to_model_msg(sent, 1, 0, 1000, "walker-walk");
  const surf::reward::SegmentPairs probe = some_pairs(2, 10);
  const Eigen::VectorXf before = held.predict(probe.first);
  surf::Rng rng(105);
  for (int k = 0; k < 300; ++k) {
    surf_msgs::RewardModel m = intact;
    switch (rng.integer(0, 5)) {
      case 0: m.format = "something/else"; break;
      case 1: m.task = "cheetah-run"; break;
      case 2: m.obs_dim = uint32_t(rng.integer(0, 1000)); if (m.obs_dim == kObs) m.obs_dim = 0; break;
      case 3: m.data.resize(size_t(rng.integer(0, int64_t(m.data.size()) - 1))); break;
      case 4: m.data.clear(); break;
      default: {
        const size_t at = size_t(rng.integer(0, int64_t(m.data.size()) - 1));
        m.data[at] = uint8_t(m.data[at] ^ uint8_t(rng.integer(1, 255)));
      }
    }
    try {
      load_model_msg(m, "walker-walk", held);
      ADD_FAILURE() << "damaged snapshot " << k << " loaded";
    } catch (const std::exception& e) {
      EXPECT_GT(std::string(e.what()).size(), 10u);
    }
    ASSERT_EQ(held.predict(probe.first), before) << "a refused snapshot changed the model (" << k << ")";
  }
  load_model_msg(intact, "walker-walk", held);
  EXPECT_EQ(held.predict(probe.first), sent.predict(probe.first));
}

}  // namespace
}  // namespace surf_reward
