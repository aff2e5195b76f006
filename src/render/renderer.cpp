#include "surf/render/renderer.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "render/gl_context.h"
#include "surf/common/check.h"
#include "tasks/mujoco_task.h"

namespace surf {
namespace {

constexpr int kMaxSide = 4096;
constexpr int kMaxSceneGeoms = 2000;

std::string camera_names(const mjModel* m) {
  std::string names;
  for (int i = 0; i < m->ncam; ++i) {
    const char* name = mj_id2name(m, mjOBJ_CAMERA, i);
    names += std::string(names.empty() ? "" : ", ") + (name != nullptr ? name : str("#", i));
  }
  return names.empty() ? "(none)" : names;
}

template <typename Field>
void check_field(const Field& field, size_t expected, const char* name) {
  require(field.size() == expected,
          str("Renderer: state ", name, " has ", field.size(), " entries, the model needs ", expected));
  for (size_t i = 0; i < field.size(); ++i)
    require(std::isfinite(field[i]), str("Renderer: state ", name, "[", i, "] is not finite"));
}

}  // namespace

struct Renderer::Impl {
  // Declaration order is destruction order in reverse: the GL context must outlive the MuJoCo GL resources.
  GlContext gl;
  MjModelPtr model;
  MjDataPtr data;
  mjvScene scene;
  mjrContext context;
  mjvOption option;
  mjvCamera camera;
  std::string task_name;  // empty: states are not checked against a task
  MujocoTask::ModelUpdater update_model;  // parts of a state that live in the model (may be empty)
  std::string camera_name;
  int width = 0;
  int height = 0;
  std::vector<unsigned char> pixels;

  Impl(MjModelPtr own_model, std::string task, const RenderOptions& options)
      : gl(options.width, options.height), model(std::move(own_model)), task_name(std::move(task)) {
    mjModel* m = model.get();
    camera_name = options.camera;
    width = options.width;
    height = options.height;
    const int cam = mj_name2id(m, mjOBJ_CAMERA, options.camera.c_str());
    require(cam >= 0,
            str("Renderer: the model has no camera '", options.camera, "'; cameras: ", camera_names(m)));
    require(width <= GlContext::max_size() && height <= GlContext::max_size(),
            str("Renderer: ", width, "x", height, " exceeds OSMesa's maximum side ", GlContext::max_size()));

    // The offscreen buffer is sized from the model at context creation; this model is the renderer's own
    // copy.
    m->vis.global.offwidth = width;
    m->vis.global.offheight = height;
    if (options.fast) {
      m->vis.quality.offsamples = 0;
      m->vis.quality.shadowsize = 0;  // no shadow map to allocate (shadows are off)
    }
    data.reset(mj_makeData(m));
    require(data != nullptr, "Renderer: MuJoCo could not allocate its data");

    mjv_defaultOption(&option);
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FIXED;
    camera.fixedcamid = cam;
    mjv_defaultScene(&scene);
    mjr_defaultContext(&context);
    mjv_makeScene(m, &scene, kMaxSceneGeoms);
    mjr_makeContext(m, &context, mjFONTSCALE_100);
    if (options.fast) {
      scene.flags[mjRND_SHADOW] = 0;
      scene.flags[mjRND_REFLECTION] = 0;
      scene.flags[mjRND_SKYBOX] = 0;
    }
    mjr_setBuffer(mjFB_OFFSCREEN, &context);
    if (context.currentBuffer != mjFB_OFFSCREEN) {
      release_mujoco_gl();
      throw std::runtime_error(
          "Renderer: MuJoCo's offscreen framebuffer is not available in this GL context");
    }
    pixels.resize(static_cast<size_t>(width) * height * 3);
    gl.release();  // every later call binds the context on its own thread
  }

  ~Impl() {
    const CurrentContext current(gl);
    release_mujoco_gl();
  }

  void release_mujoco_gl() {
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
  }

  // Sets the renderer's own data to the state's configuration and recomputes positions (incl. the camera and
  // light frames that track the torso).
  void apply(const SimState& s) {
    const mjModel* m = model.get();
    mjData* d = data.get();
    require(task_name.empty() || s.task == task_name,
            str("Renderer: the state belongs to task '", s.task, "', this renderer draws '", task_name, "'"));
    check_field(s.qpos, static_cast<size_t>(m->nq), "qpos");
    // Velocities and activations do not show; accept a state without them, but not one of another size.
    if (!s.qvel.empty()) check_field(s.qvel, static_cast<size_t>(m->nv), "qvel");
    if (!s.act.empty()) check_field(s.act, static_cast<size_t>(m->na), "act");
    if (m->nmocap > 0 || !s.mocap_pos.empty())
      check_field(s.mocap_pos, static_cast<size_t>(3 * m->nmocap), "mocap_pos");
    if (m->nmocap > 0 || !s.mocap_quat.empty())
      check_field(s.mocap_quat, static_cast<size_t>(4 * m->nmocap), "mocap_quat");
    require(std::isfinite(s.time), "Renderer: state time is not finite");

    d->time = s.time;
    std::copy(s.qpos.begin(), s.qpos.end(), d->qpos);
    if (!s.qvel.empty()) std::copy(s.qvel.begin(), s.qvel.end(), d->qvel);
    if (!s.act.empty()) std::copy(s.act.begin(), s.act.end(), d->act);
    std::copy(s.mocap_pos.begin(), s.mocap_pos.end(), d->mocap_pos);
    std::copy(s.mocap_quat.begin(), s.mocap_quat.end(), d->mocap_quat);
    if (update_model) update_model(s, model.get());
    mj_fwdPosition(m, d);
  }

  Image draw() {
    const CurrentContext current(gl);
    mjr_setBuffer(mjFB_OFFSCREEN, &context);
    const mjrRect viewport = {0, 0, width, height};
    mjv_updateScene(model.get(), data.get(), &option, nullptr, &camera, mjCAT_ALL, &scene);
    mjr_render(viewport, &scene, &context);
    mjr_readPixels(pixels.data(), nullptr, viewport, &context);
    // OpenGL's rows run bottom to top; Image rows run top to bottom.
    Image image(width, height);
    const size_t row = static_cast<size_t>(width) * 3;
    for (int y = 0; y < height; ++y)
      std::copy_n(pixels.data() + static_cast<size_t>(height - 1 - y) * row, row, image.rgb.data() + y * row);
    return image;
  }
};

namespace {

void require_size(const RenderOptions& options) {
  require(
      options.width >= 1 && options.width <= kMaxSide && options.height >= 1 && options.height <= kMaxSide,
      str("Renderer: image size must be within 1..", kMaxSide, " per side, got ", options.width, "x",
          options.height));
}

}  // namespace

Renderer::Renderer(const Task& task, const RenderOptions& options) {
  require_size(options);
  const auto* mujoco = dynamic_cast<const MujocoTask*>(&task);
  require(mujoco != nullptr, str("Renderer: task '", task.spec().name, "' is not a MuJoCo task"));
  MjModelPtr copy(mj_copyModel(nullptr, mujoco->model()));
  require(copy != nullptr, "Renderer: MuJoCo could not copy the task's model");
  impl_ = std::make_unique<Impl>(std::move(copy), task.spec().name, options);
  impl_->update_model = mujoco->model_updater();
}

Renderer::Renderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Renderer Renderer::from_model_file(const std::string& path, const RenderOptions& options) {
  require_size(options);
  return Renderer(std::make_unique<Impl>(load_model(path), "", options));
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

Image Renderer::render(const SimState& state) {
  impl_->apply(state);
  return impl_->draw();
}

std::vector<Image> Renderer::render(const std::vector<SimState>& states) {
  std::vector<Image> frames;
  frames.reserve(states.size());
  for (const SimState& s : states) frames.push_back(render(s));
  return frames;
}

int Renderer::width() const { return impl_->width; }
int Renderer::height() const { return impl_->height; }
const std::string& Renderer::camera() const { return impl_->camera_name; }

}  // namespace surf
