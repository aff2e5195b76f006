// PPE's pieces together, as the loop will wire them (docs/ppe.md §6): a Morse network trained on labelled steps
// supplies EXT's gradient and MDQ's per-step scores.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen's AVX-512 kernels
#include <gtest/gtest.h>

#include <cmath>

#include "surf/reward/mixture_query.h"
#include "surf/reward/morse_network.h"
#include "surf/rl/proximal_exploration.h"

namespace surf {
namespace {

using nn::Matrix;

constexpr int kObs = 4, kAct = 3;
const float kState[kObs] = {0.3f, -0.2f, 0.5f, 0.1f};
const float kAction[kAct] = {0.6f, -0.5f, 0.4f};

// Labelled steps of one behaviour: states around kState, actions around kAction (spread `action_noise`).
Matrix labelled_cluster(int n, double action_noise, Rng& rng) {
  Matrix rows(n, kObs + kAct);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kObs; ++k) rows(i, k) = kState[k] + static_cast<float>(rng.normal(0.0, 0.05));
    for (int k = 0; k < kAct; ++k) rows(i, kObs + k) = kAction[k] + static_cast<float>(rng.normal(0.0, action_noise));
  }
  return rows;
}

reward::MorseNetwork trained_morse(Rng& rng) {
  reward::MorseConfig config;
  config.obs_dim = kObs;
  config.action_dim = kAct;
  config.hidden = {64, 64};
  config.batch_size = 64;
  config.lr = 1e-3f;
  config.precision = nn::Precision::kFp32;
  reward::MorseNetwork morse(config, rng);
  Rng data_rng(1);
  morse.train(labelled_cluster(500, 0.1, data_rng), 300, rng);
  return morse;
}

// An actor whose Gaussian is the same in every state: mean action kAction + 0.12 (at the labelled cluster's
// edge, where M changes; at its core M is flat near 0), std 0.2 (a single Linear layer with zero weights; the bias is the output).
nn::Mlp fixed_actor(Rng& rng) {
  nn::MlpSpec spec;
  spec.input_dim = kObs;
  spec.output_dim = 2 * kAct;
  nn::Mlp actor(spec, rng, nn::Precision::kFp32);
  auto params = actor.parameters();
  params[0]->mutable_value().setZero();
  Matrix& bias = params[1]->mutable_value();
  // log std = -5 + 3.5 (tanh u + 1) = log 0.2
  const double tanh_u = (std::log(0.2) + 5.0) / 3.5 - 1.0;
  for (int k = 0; k < kAct; ++k) {
    bias(0, k) = static_cast<float>(std::atanh(kAction[k] + 0.12));
    bias(0, kAct + k) = static_cast<float>(std::atanh(tanh_u));
  }
  return actor;
}

Matrix features(const Matrix& obs, const Matrix& action) {
  Matrix rows(obs.rows(), kObs + kAct);
  rows << obs, action;
  return rows;
}

TEST(PpeComponentsTest, ExtWithTheMorseGradientCollectsLessCoveredActions) {
  Rng rng(2);
  reward::MorseNetwork morse = trained_morse(rng);
  nn::Mlp actor = fixed_actor(rng);
  Rng obs_rng(3);
  const Matrix obs = labelled_cluster(400, 0.1, obs_rng).leftCols(kObs);
  const rl::ActionGradient gradient = [&morse](const Matrix& s, const Matrix& a) {
    return morse.action_gradient(features(s, a));
  };
  const rl::ActionGradient none = [](const Matrix& s, const Matrix&) { return Matrix::Zero(s.rows(), kAct).eval(); };
  rl::ProximalExplorationConfig config;
  config.epsilon = 0.01;  // the paper's
  // The same seed gives both policies the same noise xi: the comparison is paired, action by action.
  Rng noise_a(4), noise_b(4);
  const rl::BehaviourActions ext = rl::proximal_actions(actor, obs, -5.0f, 2.0f, gradient, config, noise_a);
  const rl::BehaviourActions plain = rl::proximal_actions(actor, obs, -5.0f, 2.0f, none, config, noise_b);
  EXPECT_EQ(plain.behaviour_mean, plain.target_mean);

  const Eigen::VectorXd kl = rl::same_covariance_kl<float>(ext.behaviour_mean, ext.target_mean, ext.std);
  EXPECT_LT((kl.array() / config.epsilon - 1.0).abs().maxCoeff(), 2e-3);
  // Mean actions: the shifted one is less covered in (nearly) every state.
  const Matrix mean_t = ext.target_mean.array().tanh().matrix(), mean_e = ext.behaviour_mean.array().tanh().matrix();
  const Eigen::VectorXf m_t = morse.uncertainty(features(obs, mean_t)), m_e = morse.uncertainty(features(obs, mean_e));
  EXPECT_GE(((m_e - m_t).array() > 0).count(), 380);
  // Sampled actions, paired by noise: EXT's are less covered on average.
  const Eigen::VectorXf sampled_e = morse.uncertainty(features(obs, ext.action));
  const Eigen::VectorXf sampled_t = morse.uncertainty(features(obs, plain.action));
  EXPECT_GT(sampled_e.mean(), sampled_t.mean() + 0.01f);  // measured 0.194 vs 0.172
}

TEST(PpeComponentsTest, MdqOnMorseScoresAsksUncoveredSegmentsForTheOutOfDistributionPairs) {
  Rng rng(5);
  reward::MorseNetwork morse = trained_morse(rng);
  // Candidate pairs whose first segment repeats the labelled behaviour and whose second acts elsewhere.
  const int n = 30, length = 10;
  reward::SegmentPairs candidates(n, length, kObs + kAct);
  Rng data_rng(6);
  candidates.first = labelled_cluster(n * length, 0.05, data_rng);
  candidates.second = labelled_cluster(n * length, 0.05, data_rng);
  candidates.second.rightCols(kAct) *= -1.0f;
  for (int p = 0; p < n; ++p) candidates.origins.push_back(reward::PairOrigin{p, 0, 100 + p, 0});
  const Eigen::VectorXf m_first = morse.uncertainty(candidates.first), m_second = morse.uncertainty(candidates.second);
  EXPECT_LT(m_first.mean(), 0.2f);
  EXPECT_GT(m_second.mean(), 0.8f);

  reward::MixtureQueryConfig config;
  int out_pairs = 0, uncovered_in_out = 0, covered_in_in = 0, in_pairs = 0;
  for (int round = 0; round < 50; ++round) {
    Rng round_rng(100 + round);
    int ood = 0;
    const reward::SegmentPairs q =
        reward::mixture_queries_from_pairs(candidates, m_first, m_second, 10, config, round_rng, &ood);
    ASSERT_EQ(ood, 5);
    for (int i = 0; i < q.size(); ++i) {
      const reward::PairOrigin& o = q.origins[i];
      const int uncovered = (o.episode_first >= 100) + (o.episode_second >= 100);
      if (i < ood) {
        uncovered_in_out += uncovered;
        ++out_pairs;
      } else {
        covered_in_in += 2 - uncovered;
        ++in_pairs;
      }
    }
  }
  // Scores near 0 and 1 make P_out almost only uncovered and P_in almost only covered; uniform draws would
  // give one half each.
  EXPECT_GT(static_cast<double>(uncovered_in_out) / (2 * out_pairs), 0.9);
  EXPECT_GT(static_cast<double>(covered_in_in) / (2 * in_pairs), 0.9);
}

}  // namespace
}  // namespace surf
