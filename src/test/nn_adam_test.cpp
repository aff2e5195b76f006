// Adam against the PyTorch update formula computed independently in double, and its state save/load.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "surf/nn/adam.h"
#include "surf/nn/mlp.h"
#include "surf/nn/serialize.h"

namespace surf::nn {
namespace {

TEST(AdamTest, MatchesPytorchFormula) {
  Parameter p("p", 1, 3);
  p.mutable_value() << 1.0f, -2.0f, 0.5f;
  AdamConfig config;
  config.lr = 0.1f;
  Adam adam({&p}, config);
  double value[3] = {1.0, -2.0, 0.5}, m[3] = {0, 0, 0}, v[3] = {0, 0, 0};
  for (int t = 1; t <= 5; ++t) {
    adam.zero_grad();
    for (int j = 0; j < 3; ++j)
      p.mutable_grad()(0, j) = static_cast<float>(value[j] * (j + 1));  // d/dx (j+1)x^2/2
    double grads[3];
    for (int j = 0; j < 3; ++j) grads[j] = p.grad()(0, j);
    adam.step();
    for (int j = 0; j < 3; ++j) {
      m[j] = 0.9 * m[j] + 0.1 * grads[j];
      v[j] = 0.999 * v[j] + 0.001 * grads[j] * grads[j];
      const double m_hat = m[j] / (1 - std::pow(0.9, t)), v_hat = v[j] / (1 - std::pow(0.999, t));
      value[j] -= 0.1 * m_hat / (std::sqrt(v_hat) + 1e-8);
      EXPECT_NEAR(p.value()(0, j), value[j], 1e-5) << "step " << t << " entry " << j;
    }
  }
  EXPECT_EQ(adam.steps(), 5);
}

TEST(AdamTest, SharedOverSeveralNetsAndRejectsNonFiniteGradients) {
  MlpSpec spec;
  spec.input_dim = 3;
  spec.hidden = {4};
  spec.output_dim = 1;
  Rng rng(1);
  Mlp a(spec, rng, Precision::kFp32), b(spec, rng, Precision::kFp32);
  std::vector<Parameter*> all = a.parameters();
  for (Parameter* p : b.parameters()) all.push_back(p);
  Adam adam(all, AdamConfig{});
  const Matrix a0 = a.parameters()[0]->value(), b0 = b.parameters()[0]->value();
  for (Parameter* p : all) p->mutable_grad().setOnes();
  adam.step();
  EXPECT_NE(a.parameters()[0]->value(), a0);
  EXPECT_NE(b.parameters()[0]->value(), b0);
  const Matrix a1 = a.parameters()[0]->value();
  all[3]->mutable_grad()(0, 0) = std::nanf("");
  EXPECT_THROW(adam.step(), std::invalid_argument);
  EXPECT_EQ(a.parameters()[0]->value(), a1);  // nothing changed
  EXPECT_THROW(Adam({}, AdamConfig{}), std::invalid_argument);
  AdamConfig bad;
  bad.lr = -1.0f;
  EXPECT_THROW(Adam(all, bad), std::invalid_argument);
}

TEST(AdamTest, StepInPartsEqualsStep) {
  // Sizes with a vector body and a scalar tail (8- and 16-lane loops).
  Parameter a1("a", 5, 7), b1("b", 1, 19), a2("a", 5, 7), b2("b", 1, 19);
  Adam whole({&a1, &b1}, AdamConfig{}), parts({&a2, &b2}, AdamConfig{});
  EXPECT_EQ(parts.num_parameters(), 2u);
  EXPECT_THROW(parts.apply_step(0, 2), std::invalid_argument);  // before begin_step()
  for (int t = 1; t <= 4; ++t) {
    for (Parameter* p : {&a1, &b1, &a2, &b2}) {
      for (int64_t i = 0; i < p->size(); ++i)
        p->mutable_grad().data()[i] = std::sin(0.37f * float(i + 1) * float(t)) * (p == &b1 || p == &b2 ? 3 : 1);
    }
    whole.step();
    parts.begin_step();
    parts.apply_step(1, 2);  // any order, as two threads would
    parts.apply_step(0, 1);
  }
  EXPECT_EQ(a1.value(), a2.value());
  EXPECT_EQ(b1.value(), b2.value());
  EXPECT_EQ(whole.steps(), parts.steps());
  EXPECT_THROW(parts.apply_step(1, 3), std::invalid_argument);
}

TEST(AdamTest, StateRoundTripGivesIdenticalNextSteps) {
  const std::string path = ::testing::TempDir() + "adam_state.ckpt";
  auto make = [](Parameter& p) {
    p = Parameter("w", 2, 2);
    p.mutable_value() << 1, 2, 3, 4;
  };
  Parameter p1, p2;
  make(p1);
  make(p2);
  Adam first({&p1}, AdamConfig{});
  for (int i = 0; i < 3; ++i) {
    p1.mutable_grad().setConstant(0.3f * (i + 1));
    first.step();
  }
  BinaryWriter out;
  first.write(out);
  out.matrix("value", p1.value());
  out.save(path, "adam_test", 1);

  Adam second({&p2}, AdamConfig{});
  BinaryReader in(path, "adam_test", 1);
  second.read(in);
  in.matrix("value", p2.mutable_value(), 2, 2);
  in.expect_end();
  EXPECT_EQ(second.steps(), 3);
  p1.mutable_grad().setConstant(-0.7f);
  p2.mutable_grad().setConstant(-0.7f);
  first.step();
  second.step();
  EXPECT_EQ(p1.value(), p2.value());

  Parameter wrong("w", 3, 2);
  Adam mismatched({&wrong}, AdamConfig{});
  BinaryReader again(path, "adam_test", 1);
  EXPECT_THROW(mismatched.read(again), std::runtime_error);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace surf::nn
