// surf::SimState <-> surf_msgs/SimState, field for field (header-only, shared by the nodes and tests).
#pragma once

#include <surf_msgs/SimState.h>

#include "surf/tasks/task.h"

namespace surf_sim {

inline surf_msgs::SimState to_msg(const surf::SimState& s) {
  surf_msgs::SimState m;
  m.task = s.task;
  m.time = s.time;
  m.qpos = s.qpos;
  m.qvel = s.qvel;
  m.act = s.act;
  m.ctrl = s.ctrl;
  m.qacc_warmstart = s.qacc_warmstart;
  m.qfrc_applied = s.qfrc_applied;
  m.xfrc_applied = s.xfrc_applied;
  m.mocap_pos = s.mocap_pos;
  m.mocap_quat = s.mocap_quat;
  m.userdata = s.userdata;
  m.sensordata = s.sensordata;
  m.episode_step = static_cast<uint32_t>(s.episode_step);
  m.episode_over = s.episode_over;
  return m;
}

inline surf::SimState from_msg(const surf_msgs::SimState& m) {
  surf::SimState s;
  s.task = m.task;
  s.time = m.time;
  s.qpos = m.qpos;
  s.qvel = m.qvel;
  s.act = m.act;
  s.ctrl = m.ctrl;
  s.qacc_warmstart = m.qacc_warmstart;
  s.qfrc_applied = m.qfrc_applied;
  s.xfrc_applied = m.xfrc_applied;
  s.mocap_pos = m.mocap_pos;
  s.mocap_quat = m.mocap_quat;
  s.userdata = m.userdata;
  s.sensordata = m.sensordata;
  s.episode_step = static_cast<int>(m.episode_step);
  s.episode_over = m.episode_over;
  return s;
}

}  // namespace surf_sim
