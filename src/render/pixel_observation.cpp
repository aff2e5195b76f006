#include "surf/render/pixel_observation.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "surf/common/check.h"

namespace surf {
namespace {

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The camera a PixelTask of `task` draws with, checked before anything is built (so the Renderer member never
// sees a null task).
std::string resolved_camera(const Task* task, const PixelOptions& o) {
  require(task != nullptr, "PixelTask: no task");
  check_pixel_options(o);
  return o.camera.empty() ? pixel_camera(task->spec().name) : o.camera;
}

}  // namespace

std::string pixel_camera(const std::string& task_name) {
  if (starts_with(task_name, "quadruped-")) return "y";
  return "side";
}

void image_to_chw(const Image& image, std::vector<std::uint8_t>& out) {
  const size_t plane = static_cast<size_t>(image.width) * image.height;
  require(image.rgb.size() == plane * 3,
          str("image_to_chw: ", image.width, "x", image.height, " image has ", image.rgb.size(), " bytes"));
  out.resize(plane * 3);
  const std::uint8_t* src = image.rgb.data();
  std::uint8_t* r = out.data();
  std::uint8_t* g = r + plane;
  std::uint8_t* b = g + plane;
  for (size_t i = 0; i < plane; ++i) {
    r[i] = src[3 * i];
    g[i] = src[3 * i + 1];
    b[i] = src[3 * i + 2];
  }
}

RenderOptions pixel_render_options(const PixelOptions& o, const std::string& camera) {
  RenderOptions r;
  r.width = r.height = o.size;
  r.camera = camera;
  r.fast = o.fast;
  return r;
}

Image pixel_frame(Renderer& renderer, const Task& task, bool diverged) {
  if (diverged) return Image(renderer.width(), renderer.height());  // black
  return renderer.render(task.save_state());
}

PixelTask::PixelTask(std::unique_ptr<Task> task, const PixelOptions& options)
    : PixelEnv(options, resolved_camera(task.get(), options)),
      task_(std::move(task)),
      renderer_(*task_, pixel_render_options(options, camera())) {}

PixelTask::PixelTask(const std::string& task_name, const PixelOptions& options)
    : PixelTask(make_task(task_name), options) {}

void PixelTask::reset_frame(uint64_t seed, std::vector<std::uint8_t>& frame) {
  task_->reset(seed);
  image_to_chw(pixel_frame(renderer_, *task_, false), frame);
}

PixelStep PixelTask::step_frame(const Eigen::Ref<const Eigen::VectorXd>& action, std::vector<std::uint8_t>& frame) {
  const PixelStep out = repeat_action(*task_, action, action_repeat());
  image_to_chw(pixel_frame(renderer_, *task_, out.diverged), frame);
  return out;
}

}  // namespace surf
