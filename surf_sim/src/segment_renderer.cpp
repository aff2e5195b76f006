#include "segment_renderer.h"

#include <stdexcept>

#include "surf/common/check.h"

namespace surf_sim {

SegmentRenderer::SegmentRenderer(const std::string& task_name, const surf::RenderOptions& defaults,
                                 const SegmentRenderLimits& limits)
    : task_(surf::make_task(task_name)), defaults_(defaults), limits_(limits) {
  surf::require(limits_.max_side >= 1, "render_max_size must be at least 1");
  surf::require(limits_.max_states >= 1, "render_max_states must be at least 1");
  surf::require(limits_.max_renderers >= 1, "render_max_renderers must be at least 1");
  surf::require(defaults_.width >= 1 && defaults_.height >= 1 && defaults_.width <= limits_.max_side &&
                    defaults_.height <= limits_.max_side,
                surf::str("render_width x render_height ", defaults_.width, "x", defaults_.height,
                          " must be within 1..render_max_size (", limits_.max_side, ")"));
  task_->reset(0);  // restore_state() needs a started task; the reset state itself is never used
  try {
    renderers_.emplace_front(*task_, defaults_);
  } catch (const std::runtime_error& e) {  // no GL: serve everything else, refuse render calls
    unavailable_reason_ = e.what();
  }
}

surf::Renderer& SegmentRenderer::renderer_for(int width, int height, const std::string& camera) {
  for (auto it = renderers_.begin(); it != renderers_.end(); ++it) {
    if (it->width() == width && it->height() == height && it->camera() == camera) {
      renderers_.splice(renderers_.begin(), renderers_, it);
      return renderers_.front();
    }
  }
  surf::RenderOptions options = defaults_;
  options.width = width;
  options.height = height;
  options.camera = camera;
  renderers_.emplace_front(*task_, options);  // throws for an unknown camera (listing the model's cameras)
  if (renderers_.size() > limits_.max_renderers) renderers_.pop_back();
  return renderers_.front();
}

std::vector<surf::Image> SegmentRenderer::render(const std::vector<surf::SimState>& states, int width,
                                                 int height, const std::string& camera) {
  if (!available()) throw std::runtime_error("no renderer: " + unavailable_reason_);
  const int w = width == 0 ? defaults_.width : width;
  const int h = height == 0 ? defaults_.height : height;
  if (w < 0 || h < 0 || w > limits_.max_side || h > limits_.max_side)
    throw std::invalid_argument(surf::str("image size ", w, "x", h, " is outside 1..", limits_.max_side,
                                          " per side (render_max_size)"));
  if (states.size() > limits_.max_states)
    throw std::invalid_argument(surf::str(states.size(), " states in one request; at most ",
                                          limits_.max_states, " (render_max_states)"));
  // All states first: a bad request draws nothing.
  for (size_t i = 0; i < states.size(); ++i) {
    try {
      task_->restore_state(states[i]);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(surf::str("states[", i, "]: ", e.what()));
    }
  }
  surf::Renderer& renderer = renderer_for(w, h, camera.empty() ? defaults_.camera : camera);
  return renderer.render(states);
}

}  // namespace surf_sim
