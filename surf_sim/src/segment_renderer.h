// Renders saved simulator states for the ~render service: its own task object and long-lived renderers,
// so that rendering never touches the simulation the node steps. No ROS types here.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <string>
#include <vector>

#include "surf/render/renderer.h"
#include "surf/tasks/task.h"

namespace surf_sim {

struct SegmentRenderLimits {
  int max_side = 0;          // largest width or height a request may ask for [px]
  size_t max_states = 0;     // most states per request
  size_t max_renderers = 0;  // renderers (sizes x cameras) kept alive; the least recently used goes first
};

class SegmentRenderer {
 public:
  // Makes a task of `task_name` for rendering only and the renderer of the default options at once (a GL
  // context costs 0.1-0.2 s; later calls reuse it). Throws std::invalid_argument for bad defaults or limits
  // (e.g. a camera the model lacks). When OSMesa cannot create a context the object is still made, but
  // available() is false and render() throws std::runtime_error with the reason.
  SegmentRenderer(const std::string& task_name, const surf::RenderOptions& defaults,
                  const SegmentRenderLimits& limits);

  // One frame per state, in order. width/height 0 and an empty camera mean the defaults. Every state is
  // checked (task, field sizes, finite values) before anything is drawn; a bad one throws
  // std::invalid_argument naming its index and the problem, as do a size over the limit, too many states
  // and an unknown camera.
  std::vector<surf::Image> render(const std::vector<surf::SimState>& states, int width, int height,
                                  const std::string& camera);

  bool available() const { return unavailable_reason_.empty(); }
  const std::string& unavailable_reason() const { return unavailable_reason_; }
  const surf::RenderOptions& defaults() const { return defaults_; }
  const SegmentRenderLimits& limits() const { return limits_; }

 private:
  surf::Renderer& renderer_for(int width, int height, const std::string& camera);

  std::unique_ptr<surf::Task> task_;  // never stepped: states are restored into it to validate them
  surf::RenderOptions defaults_;
  SegmentRenderLimits limits_;
  std::list<surf::Renderer> renderers_;  // most recently used first
  std::string unavailable_reason_;
};

}  // namespace surf_sim
