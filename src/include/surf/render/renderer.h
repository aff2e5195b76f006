// Offscreen rendering of MuJoCo tasks without a display (OSMesa software GL; docs/rendering.md).
// No MuJoCo or GL types here: the renderer keeps its own model copy, data and GL context behind a pimpl.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "surf/render/image.h"
#include "surf/tasks/task.h"

namespace surf {

struct RenderOptions {
  int width = 256;              // pixels, 1 ... 4096
  int height = 256;             // pixels, 1 ... 4096
  std::string camera = "side";  // a camera of the model, by name (the tasks' `side` camera tracks the torso)
  // The fast look: no shadows, reflections, skybox or multisampling (about 10x the frame rate of the full
  // look under software GL). false keeps the model's own visual settings (shadows, reflections, its samples).
  bool fast = true;
};

// Renders RGB frames of one task's model from saved simulation states (Task::save_state()).
//
// Independence: the renderer copies the task's model when it is constructed and owns a separate mjData; a
// state is restored into that copy only, so rendering never disturbs the task (which may keep stepping,
// and may even be destroyed after the renderer is made).
//
// Threads: each Renderer owns one OSMesa GL context, current on the calling thread only for the duration of
// each of its calls. So a Renderer may be used from any thread, but by one thread at a time (it is not
// internally locked); different Renderers may render at the same time on different threads; several Renderers
// may take turns on one thread. A moved-from Renderer may only be destroyed or assigned to.
class Renderer {
 public:
  // For a MuJoCo task made by make_task(). Throws std::invalid_argument when `task` is not a MuJoCo task, the
  // size is out of range or the camera does not exist (the message lists the cameras), std::runtime_error
  // when the GL context cannot be created (OSMesa missing or out of memory).
  explicit Renderer(const Task& task, const RenderOptions& options = {});
  // For any MJCF file (tools, tests); states are then not checked against a task name.
  static Renderer from_model_file(const std::string& path, const RenderOptions& options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // One frame of `state` (positions, mocap bodies; velocities do not show). Throws std::invalid_argument
  // when the state belongs to another task, has the wrong sizes or non-finite positions.
  Image render(const SimState& state);
  // One frame per state, in order.
  std::vector<Image> render(const std::vector<SimState>& states);

  int width() const;
  int height() const;
  const std::string& camera() const;

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf
