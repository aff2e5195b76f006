#include "remote_pixel_task.h"

#include <stdexcept>

#include "surf/common/check.h"
#include "surf/render/pixel_observation.h"
#include "surf_sim/frame_conversion.h"

namespace surf_agent {
namespace {

std::string camera_of(const RemoteTask* task, const surf::PixelOptions& options) {
  if (!task) throw std::invalid_argument("remote pixel task: no task");
  return options.camera.empty() ? surf::pixel_camera(task->spec().name) : options.camera;
}

}  // namespace

RemotePixelTask::RemotePixelTask(std::unique_ptr<RemoteTask> task, const surf::PixelOptions& options,
                                 const std::string& sim_namespace, double timeout)
    : PixelEnv(options, camera_of(task.get(), options)), task_(std::move(task)) {
  surf::PixelOptions resolved = options;
  resolved.camera = camera();
  settings_ = surf_sim::to_msg(resolved);
  // A simulator without these (an older sim_node) would make every call fail: say so instead of retrying.
  const ros::Duration wait = timeout > 0 ? ros::Duration(timeout) : ros::Duration(-1);
  for (const char* name : {"/reset_pixels", "/step_pixels"}) {
    if (!ros::service::waitForService(sim_namespace + name, wait))
      throw std::runtime_error(surf::str("observation = pixels: simulator service ", sim_namespace, name,
                                         " not available after ", timeout, " s (a sim_node without pixel frames?)"));
  }
}

void RemotePixelTask::reset_frame(uint64_t seed, std::vector<std::uint8_t>& frame) {
  const auto& r = task_->reset_pixels(seed, settings_);
  try {
    surf_sim::image_msg_to_chw(r.frame, size(), frame);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(surf::str("observation = pixels: the simulator's reset sent ", e.what()));
  }
}

surf::PixelStep RemotePixelTask::step_frame(const Eigen::Ref<const Eigen::VectorXd>& action,
                                            std::vector<std::uint8_t>& frame) {
  const auto& r = task_->step_pixels(action, settings_);
  std::vector<std::uint8_t> received;
  try {
    surf_sim::image_msg_to_chw(r.frame, size(), received);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(surf::str("observation = pixels: the simulator's step sent ", e.what()));
  }
  if (r.control_steps < 1 || r.control_steps > static_cast<uint32_t>(action_repeat()))
    throw std::runtime_error(surf::str("observation = pixels: the simulator took ", r.control_steps,
                                       " control steps for one agent step (action repeat ", action_repeat(), ")"));
  frame.swap(received);
  surf::PixelStep out;
  out.reward = r.reward;
  out.control_steps = static_cast<int>(r.control_steps);
  out.time_limit = r.time_limit;
  out.diverged = r.diverged;
  return out;
}

}  // namespace surf_agent
