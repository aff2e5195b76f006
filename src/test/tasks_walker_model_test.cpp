// The project's walker.xml against the figures of DMC's walker compiled with MuJoCo 2.2.2
// (spec/dmc-reference-figures.txt, transcribed here).
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

class WalkerModel : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = load_project_model("walker.xml");
    ASSERT_TRUE(model_);
    m_ = model_.get();
  }
  MjModelPtr model_;
  const mjModel* m_ = nullptr;
};

TEST_F(WalkerModel, SizesAndOptions) {
  EXPECT_EQ(m_->nq, 9);
  EXPECT_EQ(m_->nv, 9);
  EXPECT_EQ(m_->nu, 6);
  EXPECT_EQ(m_->na, 0);
  EXPECT_EQ(m_->nbody, 8);
  EXPECT_EQ(m_->njnt, 9);
  EXPECT_EQ(m_->ngeom, 8);
  EXPECT_EQ(m_->ntendon, 0);
  EXPECT_EQ(m_->neq, 0);
  expect_options(m_, 0.0025);
}

TEST_F(WalkerModel, BodiesMassesInertias) {
  expect_bodies(m_,
                {{"torso", "world", 10.67304, {0.443156, 0.443156, 0.0254449}, {0, 0, 1.3}},
                 {"right_thigh", "torso", 4.05789, {0.0932988, 0.0932988, 0.00494146}, {0, -0.05, -0.3}},
                 {"right_leg", "right_thigh", 2.78136, {0.0723025, 0.0723025, 0.00218219}, {0, 0, -0.7}},
                 {"right_foot", "right_leg", 2.09440, {0.0139408, 0.0139408, 0.00248709}, {0.06, 0, -0.25}},
                 {"left_thigh", "torso", 4.05789, {0.0932988, 0.0932988, 0.00494146}, {0, 0.05, -0.3}},
                 {"left_leg", "left_thigh", 2.78136, {0.0723025, 0.0723025, 0.00218219}, {0, 0, -0.7}},
                 {"left_foot", "left_leg", 2.09440, {0.0139408, 0.0139408, 0.00248709}, {0.06, 0, -0.25}}},
                28.54032);
}

TEST_F(WalkerModel, Joints) {
  const double lim[3] = {0, 0.99, 0.01};  // the walker's joint-limit solimp
  auto leg = [&](const char* name, double lo, double hi, double z, double x) {
    return JointFigure{name, mjJNT_HINGE, true,       {lo, hi},  0.1,
                       0.01, 0,           {0, -1, 0}, {x, 0, z}, {lim[0], lim[1], lim[2]}};
  };
  expect_joints(m_, {{"rootz", mjJNT_SLIDE, false, {0, 0}, 0, 0, 0, {0, 0, 1}, {0, 0, 0}, {0, 0.99, 0.01}},
                     {"rootx", mjJNT_SLIDE, false, {0, 0}, 0, 0, 0, {1, 0, 0}, {0, 0, 0}, {0, 0.99, 0.01}},
                     {"rooty", mjJNT_HINGE, false, {0, 0}, 0, 0, 0, {0, 1, 0}, {0, 0, 0}, {0, 0.99, 0.01}},
                     leg("right_hip", -20, 100, 0, 0),
                     leg("right_knee", -150, 0, 0.25, 0),
                     leg("right_ankle", -45, 45, 0, -0.06),
                     leg("left_hip", -20, 100, 0, 0),
                     leg("left_knee", -150, 0, 0.25, 0),
                     leg("left_ankle", -45, 45, 0, -0.06)});
}

TEST_F(WalkerModel, Actuators) {
  expect_motors(m_, {"right_hip", "right_knee", "right_ankle", "left_hip", "left_knee", "left_ankle"},
                {100, 50, 20, 100, 50, 20});
}

TEST_F(WalkerModel, GeomsAndContacts) {
  const double f[3] = {0.7, 0.1, 0.1};
  const double q_foot[4] = {0.707107, 0, 0.707107, 0};
  auto body_geom = [&](const char* name, double r, double hl, double z, bool foot) {
    GeomFigure g{name, name, mjGEOM_CAPSULE, {r, hl, 0}, {f[0], f[1], f[2]}, 1, 0, {0, 0, z}, {1, 0, 0, 0}};
    if (foot)
      for (int k = 0; k < 4; ++k) g.quat[k] = q_foot[k];
    return g;
  };
  expect_geoms(
      m_,
      {{"floor", "world", mjGEOM_PLANE, {250, 0.8, 0.2}, {0.7, 0.1, 0.1}, 1, 1, {248, 0, 0}, {1, 0, 0, 0}},
       body_geom("torso", 0.07, 0.3, 0, false),
       body_geom("right_thigh", 0.05, 0.225, -0.225, false),
       body_geom("right_leg", 0.04, 0.25, 0, false),
       body_geom("right_foot", 0.05, 0.1, 0, true),
       body_geom("left_thigh", 0.05, 0.225, -0.225, false),
       body_geom("left_leg", 0.04, 0.25, 0, false),
       body_geom("left_foot", 0.05, 0.1, 0, true)});
}

TEST_F(WalkerModel, SensorAndCamera) {
  expect_torso_velocity_sensor(m_);
  expect_side_camera(m_);
}

}  // namespace
}  // namespace test
}  // namespace surf
