// The project's quadruped MJCF against the numbers read off DMControl's quadruped compiled with MuJoCo 2.2.2
// (spec/dmc-reference-figures.txt, transcribed here). Compiles the files directly with mj_loadXML.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kLegs[4] = {"front_left", "front_right", "back_right", "back_left"};

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr load(const std::string& file) {
  const std::string path = std::string(SURF_MODEL_DIR_DEFAULT) + "/" + file;
  char error[1000] = "";
  ModelPtr model(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  EXPECT_TRUE(model) << path << ": " << error;
  EXPECT_STREQ(error, "") << "compiler warning for " << path;
  return model;
}

// The figures carry 5-6 significant digits: compare to half a unit of the last printed digit (relative).
void expect_figure(double actual, double expected, double rel = 2e-5, const std::string& what = "") {
  EXPECT_NEAR(actual, expected, rel * std::fabs(expected) + 1e-9) << what;
}

int id(const mjModel* m, mjtObj type, const std::string& name) {
  const int found = mj_name2id(m, type, name.c_str());
  EXPECT_GE(found, 0) << "missing " << name;
  return found;
}

class QuadrupedModel : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    model_ = load(GetParam());
    ASSERT_TRUE(model_);
    m_ = model_.get();
  }
  ModelPtr model_;
  const mjModel* m_ = nullptr;
};

TEST_P(QuadrupedModel, SizesAndOptions) {
  EXPECT_EQ(m_->nq, 23);
  EXPECT_EQ(m_->nv, 22);
  EXPECT_EQ(m_->nu, 12);
  EXPECT_EQ(m_->na, 12);
  EXPECT_EQ(m_->nbody, 18);
  EXPECT_EQ(m_->njnt, 17);
  EXPECT_EQ(m_->ngeom, 20);
  EXPECT_EQ(m_->nsensor, 12);
  EXPECT_EQ(m_->nsensordata, 36);
  EXPECT_EQ(m_->ntendon, 12);
  EXPECT_EQ(m_->neq, 4);
  EXPECT_DOUBLE_EQ(m_->opt.timestep, 0.005);
  EXPECT_EQ(m_->opt.integrator, mjINT_EULER);
  EXPECT_DOUBLE_EQ(m_->opt.gravity[2], -9.81);
  EXPECT_EQ(m_->opt.iterations, 100);
  EXPECT_EQ(m_->opt.solver, mjSOL_NEWTON);
  EXPECT_EQ(m_->opt.cone, mjCONE_PYRAMIDAL);
  EXPECT_EQ(m_->opt.jacobian, mjJAC_AUTO);
  EXPECT_DOUBLE_EQ(m_->opt.tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(m_->opt.impratio, 1.0);
  EXPECT_EQ(m_->opt.noslip_iterations, 0);
  EXPECT_EQ(m_->opt.disableflags, 0);
  EXPECT_EQ(m_->opt.enableflags, 0);
  EXPECT_EQ(m_->opt.density, 0.0);
  EXPECT_EQ(m_->opt.viscosity, 0.0);
}

TEST_P(QuadrupedModel, BodiesMassesInertias) {
  struct Body {
    std::string name;
    std::string parent;
    double mass;
    std::array<double, 3> inertia, pos;
  };
  std::vector<Body> bodies = {{"torso", "world", 67.85840, {2.21083, 1.76432, 1.53224}, {0, 0, 0.57}}};
  const std::array<std::array<double, 2>, 4> hip_xy = {{{0.2, 0.2}, {0.2, -0.2}, {-0.2, -0.2}, {-0.2, 0.2}}};
  for (int leg = 0; leg < 4; ++leg) {
    const std::string l = kLegs[leg];
    bodies.push_back({"hip_" + l,
                      "torso",
                      4.28461,
                      {0.0728664, 0.0728664, 0.0130244},
                      {hip_xy[leg][0], hip_xy[leg][1], 0}});
    bodies.push_back({"knee_" + l, "hip_" + l, 2.92157, {0.050823, 0.050823, 0.00592881}, {0.3, 0, 0.11}});
    bodies.push_back(
        {"ankle_" + l, "knee_" + l, 1.53637, {0.0147484, 0.0147484, 0.00221835}, {0.25, 0, -0.25}});
    bodies.push_back({"toe_" + l, "ankle_" + l, 1.07233, {0.00274517, 0.00274517, 0.00274517}, {0, 0, -0.3}});
  }
  double total = 0;
  for (int b = 0; b < m_->nbody; ++b) total += m_->body_mass[b];
  expect_figure(total, 107.11791, 1e-6, "total mass");
  ASSERT_EQ(static_cast<int>(bodies.size()) + 1, m_->nbody);
  for (size_t i = 0; i < bodies.size(); ++i) {
    const Body& want = bodies[i];
    const int b = id(m_, mjOBJ_BODY, want.name);
    ASSERT_EQ(b, static_cast<int>(i) + 1) << want.name << " out of order";
    EXPECT_EQ(m_->body_parentid[b], id(m_, mjOBJ_BODY, want.parent)) << want.name;
    expect_figure(m_->body_mass[b], want.mass, 2e-6, want.name + " mass");
    for (int k = 0; k < 3; ++k) {
      expect_figure(m_->body_inertia[3 * b + k], want.inertia[k], 2e-5, want.name + " inertia");
      EXPECT_NEAR(m_->body_pos[3 * b + k], want.pos[k], 1e-12) << want.name << " pos";
    }
  }
  // Hips are turned about z by 45, -45, -135 and 135 degrees.
  const double yaw_deg[4] = {45, -45, -135, 135};
  for (int leg = 0; leg < 4; ++leg) {
    const int b = id(m_, mjOBJ_BODY, std::string("hip_") + kLegs[leg]);
    const double half = yaw_deg[leg] * kPi / 360.0;
    EXPECT_NEAR(m_->body_quat[4 * b], std::cos(half), 1e-6);
    EXPECT_NEAR(m_->body_quat[4 * b + 3], std::sin(half), 1e-6);
  }
}

TEST_P(QuadrupedModel, JointsRangesDampingArmature) {
  const int root = id(m_, mjOBJ_JOINT, "root");
  EXPECT_EQ(root, 0);
  EXPECT_EQ(m_->jnt_type[root], mjJNT_FREE);
  EXPECT_EQ(m_->jnt_limited[root], 0);
  EXPECT_EQ(m_->dof_damping[0], 0.0);
  EXPECT_EQ(m_->dof_armature[0], 0.0);
  EXPECT_NEAR(m_->jnt_solimp[5 * root + 0], 0.9, 1e-12);  // a freejoint keeps MuJoCo's default solimplimit
  struct Hinge {
    const char* kind;
    std::array<double, 3> axis;
    double lo_deg, hi_deg;
  };
  const Hinge hinges[4] = {{"yaw", {0, 0, 1}, -50, 50},
                           {"pitch", {0, 1, 0}, -20, 60},
                           {"knee", {0, 1, 0}, -60, 50},
                           {"ankle", {0, 1, 0}, -45, 55}};
  int expected_id = 1;
  for (const char* leg : kLegs) {
    for (const Hinge& h : hinges) {
      const std::string name = std::string(h.kind) + "_" + leg;
      const int j = id(m_, mjOBJ_JOINT, name);
      EXPECT_EQ(j, expected_id++) << name;
      EXPECT_EQ(m_->jnt_type[j], mjJNT_HINGE) << name;
      EXPECT_EQ(m_->jnt_limited[j], 1) << name;
      EXPECT_NEAR(m_->jnt_range[2 * j], h.lo_deg * kPi / 180, 1e-9) << name;
      EXPECT_NEAR(m_->jnt_range[2 * j + 1], h.hi_deg * kPi / 180, 1e-9) << name;
      const int dof = m_->jnt_dofadr[j];
      EXPECT_DOUBLE_EQ(m_->dof_damping[dof], 30.0) << name;
      EXPECT_DOUBLE_EQ(m_->dof_armature[dof], 0.01) << name;
      EXPECT_EQ(m_->jnt_stiffness[j], 0.0) << name;
      EXPECT_EQ(m_->dof_frictionloss[dof], 0.0) << name;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m_->jnt_axis[3 * j + k], h.axis[k]) << name;
      EXPECT_DOUBLE_EQ(m_->jnt_solref[2 * j], 0.02) << name;
      EXPECT_DOUBLE_EQ(m_->jnt_solimp[5 * j + 0], 0.0) << name;
      EXPECT_DOUBLE_EQ(m_->jnt_solimp[5 * j + 1], 0.99) << name;
      EXPECT_DOUBLE_EQ(m_->jnt_solimp[5 * j + 2], 0.01) << name;
    }
  }
}

TEST_P(QuadrupedModel, TendonsAndCouplingEquality) {
  auto expect_tendon = [&](const std::string& name, int expected_id,
                           const std::vector<std::pair<std::string, double>>& terms) {
    const int t = id(m_, mjOBJ_TENDON, name);
    EXPECT_EQ(t, expected_id) << name;
    ASSERT_EQ(m_->tendon_num[t], static_cast<int>(terms.size())) << name;
    for (size_t k = 0; k < terms.size(); ++k) {
      const int w = m_->tendon_adr[t] + static_cast<int>(k);
      EXPECT_EQ(m_->wrap_type[w], mjWRAP_JOINT) << name;
      EXPECT_EQ(m_->wrap_objid[w], id(m_, mjOBJ_JOINT, terms[k].first)) << name;
      EXPECT_DOUBLE_EQ(m_->wrap_prm[w], terms[k].second) << name;
    }
    EXPECT_EQ(m_->tendon_limited[t], 0) << name;
    EXPECT_EQ(m_->tendon_stiffness[t], 0.0) << name;
    EXPECT_EQ(m_->tendon_damping[t], 0.0) << name;
  };
  for (int leg = 0; leg < 4; ++leg) {
    const std::string l = kLegs[leg];
    expect_tendon("coupling_" + l, leg, {{"pitch_" + l, 0.333}, {"knee_" + l, 0.333}, {"ankle_" + l, 0.333}});
    expect_tendon("extend_" + l, 4 + 2 * leg,
                  {{"pitch_" + l, 0.25}, {"knee_" + l, -0.5}, {"ankle_" + l, 0.25}});
    expect_tendon("lift_" + l, 5 + 2 * leg, {{"pitch_" + l, 0.5}, {"ankle_" + l, -0.5}});

    const int e = id(m_, mjOBJ_EQUALITY, "coupling_" + l);
    EXPECT_EQ(m_->eq_type[e], mjEQ_TENDON);
    EXPECT_EQ(m_->eq_obj1id[e], leg);
    EXPECT_EQ(m_->eq_obj2id[e], -1);
    EXPECT_DOUBLE_EQ(m_->eq_solref[2 * e], 0.005);
    EXPECT_DOUBLE_EQ(m_->eq_solref[2 * e + 1], 0.5);
    EXPECT_DOUBLE_EQ(m_->eq_solimp[5 * e], 0.95);
    EXPECT_DOUBLE_EQ(m_->eq_solimp[5 * e + 1], 0.99);
    EXPECT_DOUBLE_EQ(m_->eq_solimp[5 * e + 2], 0.01);
    EXPECT_EQ(m_->eq_data[mjNEQDATA * e + 0], 0.0);  // polycoef 0 1 0: coupling length held at 0
    EXPECT_EQ(m_->eq_data[mjNEQDATA * e + 1], 1.0);
    EXPECT_EQ(m_->eq_data[mjNEQDATA * e + 2], 0.0);
  }
}

TEST_P(QuadrupedModel, ActuatorsArePositionServosWithFilter) {
  struct Servo {
    const char* kind;
    mjtTrn trn;
    double lo, hi;
  };
  const Servo servos[3] = {
      {"yaw", mjTRN_JOINT, -1, 1}, {"lift", mjTRN_TENDON, -1, 1.1}, {"extend", mjTRN_TENDON, -0.8, 0.8}};
  // Transmission ids from the figures, in actuator order.
  const int trnid[12] = {1, 5, 4, 5, 7, 6, 9, 9, 8, 13, 11, 10};
  int a = 0;
  for (const char* leg : kLegs) {
    for (const Servo& s : servos) {
      const std::string name = std::string(s.kind) + "_" + leg;
      EXPECT_EQ(id(m_, mjOBJ_ACTUATOR, name), a) << name;
      EXPECT_EQ(m_->actuator_trntype[a], s.trn) << name;
      EXPECT_EQ(m_->actuator_trnid[2 * a], trnid[a]) << name;
      EXPECT_EQ(m_->actuator_gear[6 * a], 1.0) << name;
      EXPECT_EQ(m_->actuator_ctrllimited[a], 1) << name;
      EXPECT_DOUBLE_EQ(m_->actuator_ctrlrange[2 * a], s.lo) << name;
      EXPECT_DOUBLE_EQ(m_->actuator_ctrlrange[2 * a + 1], s.hi) << name;
      EXPECT_EQ(m_->actuator_forcelimited[a], 0) << name;
      EXPECT_EQ(m_->actuator_dyntype[a], mjDYN_FILTER) << name;
      EXPECT_DOUBLE_EQ(m_->actuator_dynprm[mjNDYN * a], 0.1) << name;
      EXPECT_EQ(m_->actuator_gaintype[a], mjGAIN_FIXED) << name;
      EXPECT_DOUBLE_EQ(m_->actuator_gainprm[mjNGAIN * a], 1000.0) << name;
      EXPECT_EQ(m_->actuator_biastype[a], mjBIAS_AFFINE) << name;
      EXPECT_EQ(m_->actuator_biasprm[mjNBIAS * a], 0.0) << name;
      EXPECT_DOUBLE_EQ(m_->actuator_biasprm[mjNBIAS * a + 1], -1000.0) << name;
      EXPECT_EQ(m_->actuator_biasprm[mjNBIAS * a + 2], 0.0) << name;
      ++a;
    }
  }
}

TEST_P(QuadrupedModel, SensorsAtTorsoAndToes) {
  struct Sensor {
    std::string name;
    mjtSensor type;
    mjtObj objtype;
    std::string obj;
  };
  std::vector<Sensor> sensors = {{"imu_accel", mjSENS_ACCELEROMETER, mjOBJ_SITE, "torso"},
                                 {"imu_gyro", mjSENS_GYRO, mjOBJ_SITE, "torso"},
                                 {"velocimeter", mjSENS_VELOCIMETER, mjOBJ_SITE, "torso"}};
  for (const char* leg : kLegs)
    sensors.push_back({std::string("force_toe_") + leg, mjSENS_FORCE, mjOBJ_SITE, std::string("toe_") + leg});
  for (const char* leg : kLegs)
    sensors.push_back(
        {std::string("torque_toe_") + leg, mjSENS_TORQUE, mjOBJ_SITE, std::string("toe_") + leg});
  sensors.push_back({"center_of_mass", mjSENS_SUBTREECOM, mjOBJ_BODY, "torso"});
  ASSERT_EQ(m_->nsensor, static_cast<int>(sensors.size()));
  for (int s = 0; s < m_->nsensor; ++s) {
    EXPECT_EQ(id(m_, mjOBJ_SENSOR, sensors[s].name), s);
    EXPECT_EQ(m_->sensor_type[s], sensors[s].type) << sensors[s].name;
    EXPECT_EQ(m_->sensor_objtype[s], sensors[s].objtype) << sensors[s].name;
    EXPECT_EQ(m_->sensor_objid[s], id(m_, sensors[s].objtype, sensors[s].obj)) << sensors[s].name;
    EXPECT_EQ(m_->sensor_dim[s], 3) << sensors[s].name;
    EXPECT_EQ(m_->sensor_adr[s], 3 * s) << sensors[s].name;
  }
  // The sites sit at the origin of their bodies.
  for (const char* site : {"torso", "toe_front_left", "toe_front_right", "toe_back_right", "toe_back_left"}) {
    const int s = id(m_, mjOBJ_SITE, site);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m_->site_pos[3 * s + k], 0.0) << site;
  }
}

TEST_P(QuadrupedModel, GeomsAndContacts) {
  struct Geom {
    std::string name, body;
    mjtGeom type;
    std::array<double, 3> size, pos;
    double friction;
    int condim;
  };
  std::vector<Geom> geoms = {
      {"eye_r", "torso", mjGEOM_CYLINDER, {0.05, 0.106888, 0}, {0.205, -0.07, 0.1}, 1, 1},
      {"eye_l", "torso", mjGEOM_CYLINDER, {0.05, 0.106888, 0}, {0.205, 0.07, 0.1}, 1, 1},
      {"torso", "torso", mjGEOM_ELLIPSOID, {0.3, 0.27, 0.2}, {0, 0, 0}, 1, 1}};
  for (const char* leg : kLegs) {
    const std::string l = leg;
    geoms.push_back({"thigh_" + l, "hip_" + l, mjGEOM_CAPSULE, {0.08, 0.159765, 0}, {0.15, 0, 0.055}, 1, 1});
    geoms.push_back(
        {"shin_" + l, "knee_" + l, mjGEOM_CAPSULE, {0.065, 0.176777, 0}, {0.125, 0, -0.125}, 1, 1});
    geoms.push_back({"foot_" + l, "ankle_" + l, mjGEOM_CAPSULE, {0.055, 0.125, 0}, {0, 0, -0.125}, 1, 1});
    geoms.push_back({"toe_" + l, "toe_" + l, mjGEOM_SPHERE, {0.08, 0, 0}, {0, 0, 0}, 1.5, 1});
  }
  const int floor = id(m_, mjOBJ_GEOM, "floor");
  EXPECT_EQ(floor, 0);
  EXPECT_EQ(m_->geom_type[floor], mjGEOM_PLANE);
  EXPECT_EQ(m_->geom_bodyid[floor], 0);
  EXPECT_EQ(m_->geom_condim[floor], 3);
  EXPECT_DOUBLE_EQ(m_->geom_friction[3 * floor], 1.0);
  for (size_t i = 0; i < geoms.size(); ++i) {
    const Geom& want = geoms[i];
    const int g = id(m_, mjOBJ_GEOM, want.name);
    EXPECT_EQ(g, static_cast<int>(i) + 1) << want.name;
    EXPECT_EQ(m_->geom_bodyid[g], id(m_, mjOBJ_BODY, want.body)) << want.name;
    EXPECT_EQ(m_->geom_type[g], want.type) << want.name;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(m_->geom_size[3 * g + k], want.size[k], 1e-6) << want.name;
      EXPECT_NEAR(m_->geom_pos[3 * g + k], want.pos[k], 1e-6) << want.name;
    }
    EXPECT_DOUBLE_EQ(m_->geom_friction[3 * g], want.friction) << want.name;
    EXPECT_EQ(m_->geom_condim[g], want.condim) << want.name;
  }
  for (int g = 0; g < m_->ngeom; ++g) {
    const char* name = mj_id2name(m_, mjOBJ_GEOM, g);
    EXPECT_DOUBLE_EQ(m_->geom_friction[3 * g + 1], 0.005) << name;
    EXPECT_DOUBLE_EQ(m_->geom_friction[3 * g + 2], 0.0001) << name;
    EXPECT_EQ(m_->geom_contype[g], 1) << name;
    EXPECT_EQ(m_->geom_conaffinity[g], 1) << name;
    EXPECT_DOUBLE_EQ(m_->geom_solref[2 * g], 0.01) << name;
    EXPECT_DOUBLE_EQ(m_->geom_solref[2 * g + 1], 1.0) << name;
    EXPECT_DOUBLE_EQ(m_->geom_solimp[5 * g], 0.9) << name;
    EXPECT_DOUBLE_EQ(m_->geom_solimp[5 * g + 1], 0.99) << name;
    EXPECT_DOUBLE_EQ(m_->geom_solimp[5 * g + 2], 0.003) << name;
    EXPECT_EQ(m_->geom_margin[g], 0.0) << name;
    EXPECT_EQ(m_->geom_gap[g], 0.0) << name;
    EXPECT_EQ(m_->geom_priority[g], 0) << name;
  }
}

TEST_P(QuadrupedModel, HasTrackingSideCamera) {
  const int cam = id(m_, mjOBJ_CAMERA, "side");
  ASSERT_GE(cam, 0);
  EXPECT_EQ(m_->cam_mode[cam], mjCAMLIGHT_TRACKCOM);
  EXPECT_EQ(m_->cam_bodyid[cam], id(m_, mjOBJ_BODY, "torso"));
}

INSTANTIATE_TEST_SUITE_P(WalkAndRun, QuadrupedModel, ::testing::Values("quadruped.xml", "quadruped_run.xml"));

// Floor half-size = time limit (20 s) x desired speed: 10 for walk, 100 for run.
TEST(QuadrupedFloor, SizeFollowsDesiredSpeed) {
  for (const auto& [file, half] :
       {std::pair<const char*, double>{"quadruped.xml", 10.0}, {"quadruped_run.xml", 100.0}}) {
    ModelPtr m = load(file);
    ASSERT_TRUE(m);
    const int floor = mj_name2id(m.get(), mjOBJ_GEOM, "floor");
    EXPECT_DOUBLE_EQ(m->geom_size[3 * floor], half) << file;
    EXPECT_DOUBLE_EQ(m->geom_size[3 * floor + 1], half) << file;
    EXPECT_DOUBLE_EQ(m->geom_size[3 * floor + 2], 0.5) << file;
  }
}

}  // namespace
