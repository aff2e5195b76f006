// What every node of the graph does the same way with its parameters and the run's configuration (header
// only; here because every node package depends on surf_msgs).
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace surf_msgs {

// Each node loads its commented yaml (the single source of defaults), so a missing parameter is an error
// naming that file, never a silent built-in default.
template <typename T>
T required_param(const ros::NodeHandle& nh, const std::string& name, const std::string& yaml) {
  T value;
  if (!nh.getParam(name, value))
    throw std::invalid_argument("parameter ~" + name + " is required (load " + yaml + ")");
  return value;
}

// Logs every parameter of the node's private namespace (what the yaml and the launch resolved to), sorted.
inline void log_effective_params(const ros::NodeHandle& private_nh, const std::string& node) {
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  std::sort(names.begin(), names.end());
  const std::string prefix = private_nh.getNamespace() + "/";
  std::ostringstream out;
  out << node << ": effective parameters of " << private_nh.getNamespace() << ":";
  for (const auto& name : names) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    XmlRpc::XmlRpcValue value;
    if (!ros::param::get(name, value)) continue;
    out << "\n  " << name.substr(prefix.size()) << ": ";
    value.write(out);
  }
  ROS_INFO_STREAM(out.str());
}

// The text of the run's latched configuration topic (agent_node's, or a replayed bag's). The timeout is in
// wall seconds (0: forever): under simulated time the clock may not run yet, or jump to the bag's start.
inline std::string wait_for_run_config(ros::NodeHandle& nh, const std::string& topic, double timeout_s,
                                       const std::string& node) {
  ros::CallbackQueue queue;
  std::string text;
  bool received = false;
  ros::SubscribeOptions options = ros::SubscribeOptions::create<std_msgs::String>(
      topic, 1,
      [&](const std_msgs::String::ConstPtr& m) {
        text = m->data;
        received = true;
      },
      ros::VoidPtr(), &queue);
  ros::Subscriber sub = nh.subscribe(options);
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (ros::ok() && !received && (timeout_s <= 0 || ros::WallTime::now() < deadline))
    queue.callAvailable(ros::WallDuration(0.1));
  if (!received)
    throw std::runtime_error(node + ": no configuration on " + topic + " (is agent_node running? for a replay: " +
                             "is rosbag play running?)");
  return text;
}

// A warning that must reach the screen also while roscpp shuts down (Ctrl-C): rosconsole prints nothing then
// (measured: a ROS_WARN after the SIGINT was lost, a plain stderr line was not), so it goes to stderr directly,
// formatted like rosconsole's.
inline void warn_even_at_shutdown(const std::string& text) {
  if (ros::ok()) {
    ROS_WARN("%s", text.c_str());
    return;
  }
  std::fprintf(stderr, "[ WARN] [%.9f]: %s\n", ros::WallTime::now().toSec(), text.c_str());
  std::fflush(stderr);
}

}  // namespace surf_msgs
