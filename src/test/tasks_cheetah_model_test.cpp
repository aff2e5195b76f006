// The project's cheetah.xml against the figures of DMC's cheetah compiled with MuJoCo 2.2.2
// (spec/dmc-reference-figures.txt, transcribed here).
#include "tasks_test_util.h"

namespace surf {
namespace test {
namespace {

class CheetahModel : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = load_project_model("cheetah.xml");
    ASSERT_TRUE(model_);
    m_ = model_.get();
  }
  MjModelPtr model_;
  const mjModel* m_ = nullptr;
};

TEST_F(CheetahModel, SizesAndOptions) {
  EXPECT_EQ(m_->nq, 9);
  EXPECT_EQ(m_->nv, 9);
  EXPECT_EQ(m_->nu, 6);
  EXPECT_EQ(m_->na, 0);
  EXPECT_EQ(m_->nbody, 8);
  EXPECT_EQ(m_->njnt, 9);
  EXPECT_EQ(m_->ngeom, 9);
  EXPECT_EQ(m_->ntendon, 0);
  EXPECT_EQ(m_->neq, 0);
  expect_options(m_, 0.01);
}

TEST_F(CheetahModel, BodiesMassesInertias) {
  expect_bodies(m_,
                {{"torso", "world", 6.25021, {0.897118, 0.885697, 0.0179193}, {0, 0, 0.7}},
                 {"bthigh", "torso", 1.54351, {0.0168443, 0.0168443, 0.00157602}, {-0.5, 0, 0}},
                 {"bshin", "bthigh", 1.58745, {0.0182674, 0.0182674, 0.0016225}, {0.16, 0, -0.25}},
                 {"bfoot", "bshin", 1.09540, {0.00635242, 0.00635242, 0.00110191}, {-0.28, 0, -0.14}},
                 {"fthigh", "torso", 1.43808, {0.0137396, 0.0137396, 0.00146447}, {0.5, 0, 0}},
                 {"fshin", "fthigh", 1.20084, {0.00822211, 0.00822211, 0.00121347}, {-0.14, 0, -0.24}},
                 {"ffoot", "fshin", 0.88452, {0.00352911, 0.00352911, 0.000878804}, {0.13, 0, -0.18}}},
                14.0);
}

TEST_F(CheetahModel, Joints) {
  auto leg = [](const char* name, double lo, double hi, double stiffness, double damping) {
    return JointFigure{name, mjJNT_HINGE, true,      {lo, hi},  damping,
                       0.1,  stiffness,   {0, 1, 0}, {0, 0, 0}, {0.9, 0.95, 0.001}};
  };
  expect_joints(m_, {{"rootx", mjJNT_SLIDE, false, {0, 0}, 0, 0, 0, {1, 0, 0}, {0, 0, 0}, {0.9, 0.95, 0.001}},
                     {"rootz", mjJNT_SLIDE, false, {0, 0}, 0, 0, 0, {0, 0, 1}, {0, 0, 0}, {0.9, 0.95, 0.001}},
                     {"rooty", mjJNT_HINGE, false, {0, 0}, 0, 0, 0, {0, 1, 0}, {0, 0, 0}, {0.9, 0.95, 0.001}},
                     leg("bthigh", -30, 60, 240, 6),
                     leg("bshin", -50, 50, 180, 4.5),
                     leg("bfoot", -230, 50, 120, 3),
                     leg("fthigh", -57, 0.4, 180, 4.5),
                     leg("fshin", -70, 50, 120, 3),
                     leg("ffoot", -28, 28, 60, 1.5)});
}

TEST_F(CheetahModel, Actuators) {
  expect_motors(m_, {"bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"}, {120, 90, 60, 90, 60, 30});
}

TEST_F(CheetahModel, GeomsAndContacts) {
  auto g = [](const char* name, const char* body, double hl, double x, double z, double qw, double qy) {
    return GeomFigure{name, body, mjGEOM_CAPSULE, {0.046, hl, 0}, {0.4, 0.1, 0.1},
                      1,    1,    {x, 0, z},      {qw, 0, qy, 0}};
  };
  expect_geoms(
      m_,
      {{"ground", "world", mjGEOM_PLANE, {100, 0.8, 0.5}, {1, 0.005, 0.0001}, 1, 1, {98, 0, 0}, {1, 0, 0, 0}},
       g("torso", "torso", 0.5, 0, 0, 0.707107, -0.707107),
       g("head", "torso", 0.15, 0.6, 0.1, 0.906308, 0.422618),
       g("bthigh", "bthigh", 0.145, 0.1, -0.13, -0.325568, -0.945519),
       g("bshin", "bshin", 0.15, -0.14, -0.07, 0.529919, -0.848048),
       g("bfoot", "bfoot", 0.094, 0.03, -0.097, 0.991445, -0.130526),
       g("fthigh", "fthigh", 0.133, -0.07, -0.12, 0.965926, 0.258819),
       g("fshin", "fshin", 0.106, 0.065, -0.09, 0.956305, -0.292372),
       g("ffoot", "ffoot", 0.07, 0.045, -0.07, 0.956305, -0.292372)});
}

TEST_F(CheetahModel, SensorAndCamera) {
  expect_torso_velocity_sensor(m_);
  expect_side_camera(m_);
}

}  // namespace
}  // namespace test
}  // namespace surf
