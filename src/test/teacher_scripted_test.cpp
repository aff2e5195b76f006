// B-Pref scripted teachers: labels on hand-made segments, thresholds and the reference quirks.
#include "surf/teacher/scripted_teacher.h"

#include <cmath>

#include <gtest/gtest.h>

namespace surf::teacher {
namespace {

// A preset judging whole segments of `steps` steps (PEBBLE's geometry at another length).
TeacherConfig judging(const std::string& preset, int steps) {
  TeacherConfig c = teacher_preset(preset);
  c.segment = {steps, 0};
  return c;
}

RewardMatrix constant_rows(const std::vector<float>& per_step, int steps) {
  RewardMatrix m(per_step.size(), steps);
  for (size_t i = 0; i < per_step.size(); ++i) m.row(i).setConstant(per_step[i]);
  return m;
}

TEST(Preference, LabelValuesRoundTrip) {
  EXPECT_EQ(label_value(Preference::kFirst), 0);
  EXPECT_EQ(label_value(Preference::kSecond), 1);
  EXPECT_EQ(label_value(Preference::kEqual), -1);
  EXPECT_THROW(label_value(Preference::kSkip), std::invalid_argument);
  for (int y : {0, 1, -1}) EXPECT_EQ(label_value(preference_from_label(y)), y);
  EXPECT_THROW(preference_from_label(2), std::invalid_argument);
  for (auto p : {Preference::kFirst, Preference::kSecond, Preference::kEqual, Preference::kSkip})
    EXPECT_EQ(parse_preference(to_string(p)), p);
  EXPECT_THROW(parse_preference("left"), std::invalid_argument);
}

TEST(ScriptedTeacher, OraclePicksLargerSumTiesGoFirst) {
  ScriptedTeacher oracle(teacher_preset("oracle"));
  RewardMatrix a = constant_rows({0.1f, 0.5f, 0.3f}, 50);
  RewardMatrix b = constant_rows({0.2f, 0.4f, 0.3f}, 50);
  Rng rng(1);
  auto labels = oracle.label(a, b, rng);
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels[0], Preference::kSecond);
  EXPECT_EQ(labels[1], Preference::kFirst);
  EXPECT_EQ(labels[2], Preference::kFirst);  // tie -> y = 0
}

TEST(ScriptedTeacher, OracleUsesOnlyTheLabelWindow) {
  TeacherConfig config = teacher_preset("oracle");
  config.segment = {50, 5};
  ScriptedTeacher teacher(config);
  RewardMatrix a = RewardMatrix::Zero(1, 60), b = RewardMatrix::Zero(1, 60);
  a(0, 2) = 10.0f;  // outside the window: ignored
  b(0, 30) = 0.5f;
  Rng rng(1);
  EXPECT_EQ(teacher.label(a, b, rng)[0], Preference::kSecond);
  a(0, 30) = 0.6f;  // inside: counts
  EXPECT_EQ(teacher.label(a, b, rng)[0], Preference::kFirst);
}

TEST(ScriptedTeacher, MyopicWeightsLateStepsMore) {
  // First segment: reward early; second: a smaller reward at the last step. Rational: first; myopic 0.9: second.
  RewardMatrix a = RewardMatrix::Zero(1, 50), b = RewardMatrix::Zero(1, 50);
  a(0, 0) = 1.0f;
  b(0, 49) = 0.5f;
  Rng rng(3);
  EXPECT_EQ(ScriptedTeacher(teacher_preset("oracle")).label(a, b, rng)[0], Preference::kFirst);
  EXPECT_EQ(ScriptedTeacher(teacher_preset("myopic")).label(a, b, rng)[0], Preference::kSecond);
  // Exact weight gamma^(H-1-t): a at step 10 weighs 0.9^39; b slightly above / below that at the last step.
  a.setZero();
  a(0, 10) = 1.0f;
  const float w = static_cast<float>(std::pow(0.9, 39));
  b(0, 49) = w * 1.01f;
  EXPECT_EQ(ScriptedTeacher(teacher_preset("myopic")).label(a, b, rng)[0], Preference::kSecond);
  b(0, 49) = w * 0.99f;
  EXPECT_EQ(ScriptedTeacher(teacher_preset("myopic")).label(a, b, rng)[0], Preference::kFirst);
}

TEST(ScriptedTeacher, NoisyMatchesSigmoidStatistically) {
  ScriptedTeacher noisy(teacher_preset("noisy"));  // beta = 1
  const int n = 20000;
  // Sum difference R1 - R0 = 50 * 0.02 = 1.0 -> P(second) = sigmoid(1) = 0.7311.
  RewardMatrix a = RewardMatrix::Constant(n, 50, 0.10f), b = RewardMatrix::Constant(n, 50, 0.12f);
  Rng rng(7);
  auto labels = noisy.label(a, b, rng);
  int second = 0;
  for (auto p : labels) second += p == Preference::kSecond;
  const double expected = 1.0 / (1.0 + std::exp(-1.0));
  const double sd = std::sqrt(expected * (1 - expected) / n);
  EXPECT_NEAR(second / double(n), expected, 4 * sd);
}

TEST(ScriptedTeacher, MistakeFlipsAboutEps) {
  ScriptedTeacher mistake(teacher_preset("mistake"));  // eps 0.1
  const int n = 20000;
  RewardMatrix a = RewardMatrix::Constant(n, 50, 0.0f), b = RewardMatrix::Constant(n, 50, 1.0f);
  Rng rng(11);
  auto labels = mistake.label(a, b, rng);
  int flipped = 0;
  for (auto p : labels) flipped += p == Preference::kFirst;
  EXPECT_NEAR(flipped / double(n), 0.1, 4 * std::sqrt(0.09 / n));
}

TEST(ScriptedTeacher, ThresholdsIncludingDoubleMultiplicationQuirk) {
  ScriptedTeacher skip(teacher_preset("skip"));
  // margin = mean(200, 400) * 50 / 1000 = 15.
  skip.update_thresholds({200.0, 400.0}, /*first_round=*/true);
  EXPECT_DOUBLE_EQ(skip.skip_threshold(), 15.0 * 0.1);
  EXPECT_DOUBLE_EQ(skip.equal_threshold(), 0.0);
  skip.update_thresholds({200.0, 400.0}, /*first_round=*/false);
  EXPECT_DOUBLE_EQ(skip.skip_threshold(), 15.0 * 0.1 * 0.1);

  TeacherConfig fixed = teacher_preset("equal");
  fixed.threshold_double_multiplication = false;
  ScriptedTeacher equal(fixed);
  equal.update_thresholds({300.0}, false);
  EXPECT_DOUBLE_EQ(equal.equal_threshold(), 15.0 * 0.1);
  EXPECT_THROW(equal.update_thresholds({}, true), std::invalid_argument);

  // The margin follows the judged length, not a fixed 50 (and not the stored length with SURF's margins):
  // mean(300) * 40 / 1000 = 12.
  TeacherConfig short_segments = teacher_preset("skip");
  short_segments.segment = {40, 5};
  ScriptedTeacher skip40(short_segments);
  skip40.update_thresholds({300.0}, /*first_round=*/true);
  EXPECT_DOUBLE_EQ(skip40.skip_threshold(), 12.0 * 0.1);
}

TEST(ScriptedTeacher, SkipDropsPairsAtOrBelowThreshold) {
  ScriptedTeacher skip(judging("skip", 8));
  skip.set_thresholds(1.0, 0.0);
  // Sums over 8 steps (exact in binary): pair 0 max = 1.0 (== threshold -> dropped), pair 1 max = 2.0 (kept),
  // pair 2 max = 0.5 (dropped).
  RewardMatrix a = constant_rows({0.125f, 0.25f, 0.0625f}, 8), b = constant_rows({0.0625f, 0.125f, 0.03125f}, 8);
  Rng rng(5);
  auto labels = skip.label(a, b, rng);
  EXPECT_EQ(labels[0], Preference::kSkip);
  EXPECT_EQ(labels[1], Preference::kFirst);
  EXPECT_EQ(labels[2], Preference::kSkip);
}

TEST(ScriptedTeacher, AllSkippedGivesZeroLabels) {
  ScriptedTeacher skip(teacher_preset("skip"));
  skip.set_thresholds(100.0, 0.0);
  RewardMatrix a = RewardMatrix::Constant(4, 50, 0.5f), b = RewardMatrix::Constant(4, 50, 0.2f);
  Rng rng(5);
  for (auto p : skip.label(a, b, rng)) EXPECT_EQ(p, Preference::kSkip);
  // Empty batch: nothing to label, no error.
  EXPECT_TRUE(skip.label(RewardMatrix(0, 50), RewardMatrix(0, 50), rng).empty());
}

TEST(ScriptedTeacher, EqualIsStrictAndOverridesTheLabel) {
  ScriptedTeacher equal(judging("equal", 8));
  equal.set_thresholds(0.0, 1.0);
  // |dR| over 8 steps: 0.5 (equal), 1.5 (not), 2.0 (not).
  RewardMatrix a = constant_rows({0.125f, 0.3125f, 0.375f}, 8), b = constant_rows({0.1875f, 0.125f, 0.125f}, 8);
  Rng rng(5);
  auto labels = equal.label(a, b, rng);
  EXPECT_EQ(labels[0], Preference::kEqual);
  EXPECT_EQ(labels[1], Preference::kFirst);
  EXPECT_EQ(labels[2], Preference::kFirst);
  // Exactly at the threshold is not equal (strict <).
  RewardMatrix c = RewardMatrix::Zero(1, 8), d = RewardMatrix::Zero(1, 8);
  d(0, 0) = 1.0f;
  EXPECT_EQ(equal.label(c, d, rng)[0], Preference::kSecond);
}

TEST(ScriptedTeacher, SurfSkipQuirkRecomputesEqualTestOnWholeSegment) {
  TeacherConfig config = teacher_preset("skip");
  config.eps_equal = 0.1;
  config.segment = {50, 5};
  RewardMatrix a = RewardMatrix::Constant(1, 60, 0.5f), b = RewardMatrix::Constant(1, 60, 0.5f);
  b(0, 30) += 0.2f;  // window difference 0.2 (< 1 -> equal) ...
  a(0, 0) += 3.0f;   // ... but over all 60 steps the difference is 2.8 (not equal)
  Rng rng(9);
  ScriptedTeacher quirk(config);
  quirk.set_thresholds(1.0, 1.0);
  EXPECT_EQ(quirk.label(a, b, rng)[0], Preference::kSecond);  // not equal; label still from the window
  config.skip_recomputes_whole_segment = false;
  ScriptedTeacher fixed(config);
  fixed.set_thresholds(1.0, 1.0);
  EXPECT_EQ(fixed.label(a, b, rng)[0], Preference::kEqual);
  // Without an active skip threshold, the window sums are used either way.
  quirk.set_thresholds(0.0, 1.0);
  EXPECT_EQ(quirk.label(a, b, rng)[0], Preference::kEqual);
}

TEST(ScriptedTeacher, BadInputIsAnError) {
  ScriptedTeacher oracle(teacher_preset("oracle"));
  Rng rng(1);
  EXPECT_THROW(oracle.label(RewardMatrix::Zero(2, 50), RewardMatrix::Zero(3, 50), rng), std::invalid_argument);
  RewardMatrix nan = RewardMatrix::Zero(1, 50);
  nan(0, 3) = std::nanf("");
  EXPECT_THROW(oracle.label(nan, RewardMatrix::Zero(1, 50), rng), std::invalid_argument);
  TeacherConfig config;
  config.segment = {50, 5};
  EXPECT_THROW(ScriptedTeacher(config).label(RewardMatrix::Zero(1, 50), RewardMatrix::Zero(1, 50), rng),
               std::invalid_argument);
  EXPECT_THROW(teacher_preset("grumpy"), std::invalid_argument);
  config = TeacherConfig{};
  config.gamma = 0.0;
  EXPECT_THROW(ScriptedTeacher{config}, std::invalid_argument);
}

TEST(ScriptedTeacher, PresetsHaveReadmeValues) {
  EXPECT_EQ(teacher_preset_names().size(), 6u);
  EXPECT_DOUBLE_EQ(teacher_preset("oracle").beta, -1.0);
  EXPECT_DOUBLE_EQ(teacher_preset("noisy").beta, 1.0);
  EXPECT_DOUBLE_EQ(teacher_preset("myopic").gamma, 0.9);
  EXPECT_DOUBLE_EQ(teacher_preset("mistake").eps_mistake, 0.1);
  EXPECT_DOUBLE_EQ(teacher_preset("skip").eps_skip, 0.1);
  EXPECT_DOUBLE_EQ(teacher_preset("equal").eps_equal, 0.1);
}

}  // namespace
}  // namespace surf::teacher
