// Shared helpers of the tasks tests: compile a project model, compare with transcribed reference figures,
// and drive a task with seeded random actions while watching for MuJoCo warnings.
#pragma once

#include <algorithm>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "tasks/mujoco_task.h"

namespace surf {
namespace test {

constexpr double kDeg = M_PI / 180.0;

inline MjModelPtr load_project_model(const std::string& file) {
  const std::string path = std::string(SURF_MODEL_DIR_DEFAULT) + "/" + file;
  char error[1000] = "";
  MjModelPtr model(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  EXPECT_TRUE(model) << path << ": " << error;
  EXPECT_STREQ(error, "") << "compiler warning for " << path;
  return model;
}

// The figures print 5-6 significant digits: compare to within a couple of units of the last digit.
inline void expect_figure(double actual, double expected, const std::string& what, double rel = 2e-5) {
  EXPECT_NEAR(actual, expected, rel * std::fabs(expected) + 1e-9) << what;
}

inline int object_id(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  EXPECT_GE(id, 0) << "model has no object named " << name;
  return id;
}

// A body row of the figures: name, parent name, mass, principal inertia, position in the parent.
struct BodyFigure {
  const char* name;
  const char* parent;
  double mass;
  double inertia[3];
  double pos[3];
};

// A joint row: name, type, limited, range in degrees, damping, armature, stiffness, axis, position.
struct JointFigure {
  const char* name;
  int type;
  bool limited;
  double range_deg[2];
  double damping, armature, stiffness;
  double axis[3];
  double pos[3];
  double solimp[3];
};

// A geom row: name, body, type, size, friction, contype, conaffinity, position, quaternion (w x y z).
struct GeomFigure {
  const char* name;
  const char* body;
  int type;
  double size[3];
  double friction[3];
  int contype, conaffinity;
  double pos[3];
  double quat[4];
};

inline void expect_bodies(const mjModel* m, const std::vector<BodyFigure>& bodies, double total_mass) {
  ASSERT_EQ(m->nbody, static_cast<int>(bodies.size()) + 1);
  double total = 0;
  for (int b = 0; b < m->nbody; ++b) total += m->body_mass[b];
  expect_figure(total, total_mass, "total mass");
  for (const auto& f : bodies) {
    const int b = object_id(m, mjOBJ_BODY, f.name);
    if (b < 0) continue;
    EXPECT_EQ(m->body_parentid[b], object_id(m, mjOBJ_BODY, f.parent)) << f.name;
    expect_figure(m->body_mass[b], f.mass, std::string(f.name) + " mass");
    for (int k = 0; k < 3; ++k) {
      expect_figure(m->body_inertia[3 * b + k], f.inertia[k],
                    std::string(f.name) + " inertia " + std::to_string(k));
      EXPECT_NEAR(m->body_pos[3 * b + k], f.pos[k], 1e-12) << f.name << " pos " << k;
    }
    EXPECT_EQ(m->body_quat[4 * b], 1.0) << f.name << " body frames are unrotated";
  }
}

inline void expect_joints(const mjModel* m, const std::vector<JointFigure>& joints) {
  ASSERT_EQ(m->njnt, static_cast<int>(joints.size()));
  for (int j = 0; j < m->njnt; ++j) {
    const JointFigure& f = joints[j];
    EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, j), f.name) << "joint order";
    EXPECT_EQ(m->jnt_type[j], f.type) << f.name;
    EXPECT_EQ(m->jnt_limited[j] != 0, f.limited) << f.name;
    if (f.limited) {
      EXPECT_NEAR(m->jnt_range[2 * j], f.range_deg[0] * kDeg, 1e-12) << f.name;
      EXPECT_NEAR(m->jnt_range[2 * j + 1], f.range_deg[1] * kDeg, 1e-12) << f.name;
    }
    const int dof = m->jnt_dofadr[j];
    EXPECT_DOUBLE_EQ(m->dof_damping[dof], f.damping) << f.name;
    EXPECT_DOUBLE_EQ(m->dof_armature[dof], f.armature) << f.name;
    EXPECT_DOUBLE_EQ(m->jnt_stiffness[j], f.stiffness) << f.name;
    EXPECT_EQ(m->dof_frictionloss[dof], 0.0) << f.name;
    EXPECT_EQ(m->qpos_spring[m->jnt_qposadr[j]], 0.0) << f.name << " spring reference";
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(m->jnt_axis[3 * j + k], f.axis[k], 1e-12) << f.name << " axis " << k;
      EXPECT_NEAR(m->jnt_pos[3 * j + k], f.pos[k], 1e-12) << f.name << " pos " << k;
      EXPECT_DOUBLE_EQ(m->jnt_solimp[mjNIMP * j + k], f.solimp[k]) << f.name << " solimplimit " << k;
    }
    EXPECT_DOUBLE_EQ(m->jnt_solref[mjNREF * j], 0.02) << f.name;
    EXPECT_DOUBLE_EQ(m->jnt_solref[mjNREF * j + 1], 1.0) << f.name;
    EXPECT_EQ(m->jnt_margin[j], 0.0) << f.name;
  }
}

// Motors on the joints named in `names` (actuator order), with these gears and ctrlrange [-1, 1].
inline void expect_motors(const mjModel* m, const std::vector<std::string>& names,
                          const std::vector<double>& gears) {
  ASSERT_EQ(m->nu, static_cast<int>(names.size()));
  EXPECT_EQ(m->na, 0);
  for (int i = 0; i < m->nu; ++i) {
    EXPECT_EQ(mj_id2name(m, mjOBJ_ACTUATOR, i), names[i]) << "actuator order";
    EXPECT_EQ(m->actuator_trntype[i], mjTRN_JOINT);
    EXPECT_EQ(m->actuator_trnid[2 * i], object_id(m, mjOBJ_JOINT, names[i])) << names[i];
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * i], gears[i]) << names[i];
    EXPECT_TRUE(m->actuator_ctrllimited[i]) << names[i];
    EXPECT_EQ(m->actuator_ctrlrange[2 * i], -1.0) << names[i];
    EXPECT_EQ(m->actuator_ctrlrange[2 * i + 1], 1.0) << names[i];
    EXPECT_EQ(m->actuator_dyntype[i], mjDYN_NONE);
    EXPECT_EQ(m->actuator_gaintype[i], mjGAIN_FIXED);
    EXPECT_EQ(m->actuator_gainprm[mjNGAIN * i], 1.0);
    EXPECT_EQ(m->actuator_biastype[i], mjBIAS_NONE);
  }
}

inline void expect_geoms(const mjModel* m, const std::vector<GeomFigure>& geoms) {
  ASSERT_EQ(m->ngeom, static_cast<int>(geoms.size()));
  for (int g = 0; g < m->ngeom; ++g) {
    const GeomFigure& f = geoms[g];
    EXPECT_STREQ(mj_id2name(m, mjOBJ_GEOM, g), f.name) << "geom order";
    EXPECT_EQ(m->geom_bodyid[g], object_id(m, mjOBJ_BODY, f.body)) << f.name;
    EXPECT_EQ(m->geom_type[g], f.type) << f.name;
    EXPECT_EQ(m->geom_contype[g], f.contype) << f.name;
    EXPECT_EQ(m->geom_conaffinity[g], f.conaffinity) << f.name;
    EXPECT_EQ(m->geom_condim[g], 3) << f.name;
    EXPECT_EQ(m->geom_priority[g], 0) << f.name;
    EXPECT_EQ(m->geom_margin[g], 0.0) << f.name;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(m->geom_size[3 * g + k], f.size[k], 1e-12) << f.name << " size " << k;
      EXPECT_DOUBLE_EQ(m->geom_friction[3 * g + k], f.friction[k]) << f.name << " friction " << k;
      EXPECT_NEAR(m->geom_pos[3 * g + k], f.pos[k], 1e-12) << f.name << " pos " << k;
    }
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(m->geom_quat[4 * g + k], f.quat[k], 1e-6) << f.name << " quat " << k;
    EXPECT_DOUBLE_EQ(m->geom_solref[mjNREF * g], 0.02) << f.name;
    EXPECT_DOUBLE_EQ(m->geom_solref[mjNREF * g + 1], 1.0) << f.name;
    const double solimp[5] = {0.9, 0.95, 0.001, 0.5, 2};
    for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(m->geom_solimp[mjNIMP * g + k], solimp[k]) << f.name;
  }
}

// DMC's defaults of the physics options all three domains share, and the domain's timestep.
inline void expect_options(const mjModel* m, double timestep) {
  EXPECT_DOUBLE_EQ(m->opt.timestep, timestep);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_EQ(m->opt.gravity[0], 0.0);
  EXPECT_EQ(m->opt.gravity[1], 0.0);
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], -9.81);
  EXPECT_EQ(m->opt.iterations, 100);
  EXPECT_EQ(m->opt.solver, mjSOL_NEWTON);
  EXPECT_EQ(m->opt.cone, mjCONE_PYRAMIDAL);
  EXPECT_EQ(m->opt.jacobian, mjJAC_AUTO);
  EXPECT_DOUBLE_EQ(m->opt.tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(m->opt.impratio, 1.0);
  EXPECT_EQ(m->opt.noslip_iterations, 0);
  EXPECT_EQ(m->opt.disableflags, 0);
  EXPECT_EQ(m->opt.enableflags, 0);
  EXPECT_EQ(m->opt.o_margin, 0.0);
  EXPECT_EQ(m->opt.density, 0.0);
  EXPECT_EQ(m->opt.viscosity, 0.0);
}

// The torso-subtree linear velocity sensor every DMC planar domain reads its speed from.
inline void expect_torso_velocity_sensor(const mjModel* m) {
  ASSERT_EQ(m->nsensor, 1);
  EXPECT_EQ(m->nsensordata, 3);
  EXPECT_STREQ(mj_id2name(m, mjOBJ_SENSOR, 0), "torso_subtreelinvel");
  EXPECT_EQ(m->sensor_type[0], mjSENS_SUBTREELINVEL);
  EXPECT_EQ(m->sensor_objtype[0], mjOBJ_BODY);
  EXPECT_EQ(m->sensor_objid[0], object_id(m, mjOBJ_BODY, "torso"));
}

// A tracking camera called "side" for the renderer, as DMC's.
inline void expect_side_camera(const mjModel* m) {
  const int cam = object_id(m, mjOBJ_CAMERA, "side");
  if (cam >= 0) {
    EXPECT_EQ(m->cam_mode[cam], mjCAMLIGHT_TRACKCOM);
  }
}

// Total count of physics warnings (all but the rendering-only mjWARN_VGEOMFULL) in `d`.
inline int physics_warnings(const mjData* d) {
  int total = 0;
  for (int i = 0; i < mjNWARNING; ++i)
    if (i != mjWARN_VGEOMFULL) total += d->warning[i].number;
  return total;
}

// A uniform random action in [-1, 1]^n.
inline Eigen::VectorXd random_action(Rng& rng, int n) {
  Eigen::VectorXd a(n);
  for (int i = 0; i < n; ++i) a[i] = rng.uniform(-1.0, 1.0);
  return a;
}

// Smallest and largest reward over random-action rollouts (episodes reset from seed_base, seed_base + 1, ...),
// asserting (gtest) that no step diverges and every reward lies in [0, 1].
struct RewardRange {
  double lo = 1.0, hi = 0.0;
};
inline RewardRange random_rollout_reward_range(Task& task, Rng& rng, uint64_t seed_base, int episodes, int steps) {
  RewardRange range;
  const int action_dim = task.spec().action_dim;
  for (int episode = 0; episode < episodes; ++episode) {
    task.reset(seed_base + episode);
    for (int t = 0; t < steps; ++t) {
      const StepResult r = task.step(random_action(rng, action_dim));
      EXPECT_FALSE(r.diverged) << r.divergence;
      EXPECT_GE(r.reward, 0.0);
      EXPECT_LE(r.reward, 1.0);
      range.lo = std::min(range.lo, r.reward);
      range.hi = std::max(range.hi, r.reward);
      if (r.done()) break;
    }
  }
  return range;
}

}  // namespace test
}  // namespace surf
