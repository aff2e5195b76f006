// Test helper: two SimStates equal in every field (what an exact save / restore or a round trip must keep).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "surf/tasks/task.h"

namespace surf::test {

inline void expect_same_sim_state(const SimState& got, const SimState& want, const std::string& where) {
  EXPECT_EQ(got.task, want.task) << where;
  EXPECT_EQ(got.time, want.time) << where;
  EXPECT_EQ(got.qpos, want.qpos) << where;
  EXPECT_EQ(got.qvel, want.qvel) << where;
  EXPECT_EQ(got.act, want.act) << where;
  EXPECT_EQ(got.ctrl, want.ctrl) << where;
  EXPECT_EQ(got.qacc_warmstart, want.qacc_warmstart) << where;
  EXPECT_EQ(got.qfrc_applied, want.qfrc_applied) << where;
  EXPECT_EQ(got.xfrc_applied, want.xfrc_applied) << where;
  EXPECT_EQ(got.mocap_pos, want.mocap_pos) << where;
  EXPECT_EQ(got.mocap_quat, want.mocap_quat) << where;
  EXPECT_EQ(got.userdata, want.userdata) << where;
  EXPECT_EQ(got.sensordata, want.sensordata) << where;
  EXPECT_EQ(got.episode_step, want.episode_step) << where;
  EXPECT_EQ(got.episode_over, want.episode_over) << where;
}

}  // namespace surf::test
