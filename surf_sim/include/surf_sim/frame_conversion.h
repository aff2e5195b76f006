// Pixel observation frames <-> messages (header-only, shared by sim_node, the agent and tests): surf::Image and
// the core's channel-major (CHW) frames <-> rgb8 sensor_msgs/Image, surf::PixelOptions <-> surf_msgs/PixelSettings.
#pragma once

#include <sensor_msgs/Image.h>
#include <surf_msgs/PixelSettings.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "surf/common/check.h"
#include "surf/render/image.h"
#include "surf/render/pixel_env.h"

namespace surf_sim {

inline sensor_msgs::Image to_image_msg(const surf::Image& image, const std::string& camera) {
  sensor_msgs::Image msg;
  msg.header.frame_id = camera;
  msg.width = static_cast<uint32_t>(image.width);
  msg.height = static_cast<uint32_t>(image.height);
  msg.encoding = "rgb8";
  msg.is_bigendian = 0;
  msg.step = static_cast<uint32_t>(image.width) * 3;
  msg.data = image.rgb;
  return msg;
}

// A CHW frame (3 x size x size bytes, the core's layout) as an rgb8 image message.
inline sensor_msgs::Image chw_to_image_msg(const std::vector<std::uint8_t>& chw, int size, const std::string& camera) {
  const size_t plane = static_cast<size_t>(size) * size;
  if (size < 1 || chw.size() != 3 * plane)
    throw std::invalid_argument(surf::str("chw_to_image_msg: ", chw.size(), " bytes are not a 3x", size, "x", size, " frame"));
  sensor_msgs::Image msg;
  msg.header.frame_id = camera;
  msg.width = msg.height = static_cast<uint32_t>(size);
  msg.encoding = "rgb8";
  msg.step = static_cast<uint32_t>(size) * 3;
  msg.data.resize(3 * plane);
  for (size_t i = 0; i < plane; ++i)
    for (size_t c = 0; c < 3; ++c) msg.data[3 * i + c] = chw[c * plane + i];
  return msg;
}

// An observation frame received from a simulator into CHW bytes, checked against the run's frame size: a frame
// of another size, encoding or row stride, or with the wrong number of bytes, throws std::invalid_argument
// saying what came and what was expected (nothing is written to `out` then).
inline void image_msg_to_chw(const sensor_msgs::Image& msg, int size, std::vector<std::uint8_t>& out) {
  const size_t plane = static_cast<size_t>(size) * size;
  if (msg.encoding != "rgb8" || msg.width != static_cast<uint32_t>(size) || msg.height != static_cast<uint32_t>(size) ||
      msg.step != 3u * msg.width || msg.data.size() != 3 * plane)
    throw std::invalid_argument(surf::str("a ", msg.width, "x", msg.height, " '", msg.encoding, "' frame (row stride ",
                                          msg.step, ", ", msg.data.size(), " bytes); this run's frames are ", size,
                                          "x", size, " rgb8 (", 3 * plane, " bytes)"));
  out.resize(3 * plane);
  for (size_t i = 0; i < plane; ++i)
    for (size_t c = 0; c < 3; ++c) out[c * plane + i] = msg.data[3 * i + c];
}

inline surf_msgs::PixelSettings to_msg(const surf::PixelOptions& o) {
  surf_msgs::PixelSettings m;
  m.size = static_cast<uint32_t>(o.size);
  m.action_repeat = static_cast<uint32_t>(o.action_repeat);
  m.camera = o.camera;
  m.fast = o.fast;
  return m;
}

// frame_stack is the agent's (the simulator sends single frames); sizes beyond int are refused by the checks.
inline surf::PixelOptions from_msg(const surf_msgs::PixelSettings& m) {
  surf::PixelOptions o;
  o.size = static_cast<int>(std::min<uint32_t>(m.size, 1u << 30));
  o.action_repeat = static_cast<int>(std::min<uint32_t>(m.action_repeat, 1u << 30));
  o.camera = m.camera;
  o.fast = m.fast;
  return o;
}

}  // namespace surf_sim
