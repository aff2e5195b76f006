// surf_bench_tasks: per task, control steps/s through the Task interface next to the same physics done with
// raw mj_step calls on the same model (the limit), offscreen render frames/s at 256x256, and for the DMC tasks the
// pixel observations' figures (84x84 from the pixel camera; docs/rendering.md).
#include "bench_report.h"
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "surf/common/rng.h"
#include "surf/tasks/task.h"
#include "tasks/metaworld_scripted.h"
#include "tasks/mujoco_task.h"

#if __has_include("surf/render/renderer.h")
#include "surf/render/pixel_observation.h"
#include "surf/render/renderer.h"
#define SURF_BENCH_HAS_RENDER 1
#else
#define SURF_BENCH_HAS_RENDER 0
#endif

namespace {

using Clock = std::chrono::steady_clock;

using surf::bench::Record;

struct Options {
  double seconds = 2.0;  // per measurement
  std::string json;
  std::vector<std::string> tasks;  // empty: all
  bool render = true;
  bool pixels = true;  // pixel observation figures for the DMC tasks
  int size = 256;
  int success_episodes = 50;  // Meta-world tasks: episodes per success-rate record (0: none)
};

void usage() {
  std::cout
      << "usage: surf_bench_tasks [--json FILE] [--seconds S] [--tasks a,b,...] [--no-render] [--no-pixels] "
         "[--size N]\n"
         "\n"
         "For each task (default: all of surf::task_names()) measures, in one run on this machine:\n"
         "  env_steps_per_s/<task>    control steps/s through Task::step (random actions, resets at episode "
         "end)\n"
         "  mj_step_per_s/<task>      control steps/s done as <substeps> raw mj_step calls on the same "
         "model\n"
         "                            (same physics work, no interface): the limit for the first figure\n"
         "  render_fps/<task>/<N>     offscreen frames/s at NxN (camera 'side', fast look) from saved "
         "states\n"
         "For the DMC tasks (not mw-*) also, unless --no-pixels:\n"
         "  pixel_render_fps/<task>   frames/s at 84x84 from the task's pixel camera (walker, cheetah 'side', "
         "quadruped 'y'),\n"
         "                            fast look, from saved states (the render alone)\n"
         "  pixel_agent_steps_per_s/<task>  PixelTask agent steps/s: 2 control steps + one 84x84 render + the "
         "3-frame\n"
         "                            stack, random actions, resets included\n"
         "Env and raw loops alternate in 0.25 s slices for 2S seconds in all (load changes hit both alike), "
         "render\n"
         "runs S seconds; each figure is the median slice rate. S defaults to 2. The env figure includes "
         "its\n"
         "resets (cheetah: 200 settle steps per 1000-step episode).\n"
         "For the Meta-world tasks (mw-*) also, over --success-episodes E randomised episodes (default 50, 0: "
         "skip):\n"
         "  scripted_success/<task>   fraction of episodes the task's scripted controller succeeds in (at any "
         "step)\n"
         "  random_success/<task>     the same for uniform random actions\n"
         "--json writes [{\"name\",\"value\",\"unit\"}, ...].\n";
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      usage();
      std::exit(0);
    } else if (a == "--json") {
      o.json = value();
    } else if (a == "--seconds") {
      o.seconds = std::stod(value());
      if (!(o.seconds > 0)) throw std::invalid_argument("--seconds must be > 0");
    } else if (a == "--tasks") {
      std::stringstream list(value());
      for (std::string name; std::getline(list, name, ',');)
        if (!name.empty()) o.tasks.push_back(name);
    } else if (a == "--no-render") {
      o.render = false;
    } else if (a == "--no-pixels") {
      o.pixels = false;
    } else if (a == "--success-episodes") {
      o.success_episodes = std::stoi(value());
      if (o.success_episodes < 0) throw std::invalid_argument("--success-episodes must be >= 0");
    } else if (a == "--size") {
      o.size = std::stoi(value());
    } else {
      throw std::invalid_argument("unknown argument '" + a + "' (see --help)");
    }
  }
  return o;
}

// Runs `batch` (which does `per_batch` units of work) repeatedly for `seconds`; returns units per second.
double rate(double seconds, int per_batch, const std::function<void()>& batch) {
  long units = 0;
  const auto start = Clock::now();
  double elapsed = 0;
  do {
    batch();
    units += per_batch;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return units / elapsed;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The machine is shared: alternate short slices of each workload so that load changes hit all of them alike,
// and report each one's median slice rate. Returns one rate per workload.
std::vector<double> interleaved(double seconds, int per_batch,
                                const std::vector<std::function<void()>>& batches) {
  const double slice = 0.25;
  const int rounds = std::max(3, static_cast<int>(seconds / slice + 0.5));
  std::vector<std::vector<double>> rates(batches.size());
  for (const auto& batch : batches) batch();  // warm-up
  for (int r = 0; r < rounds; ++r)
    for (size_t i = 0; i < batches.size(); ++i) rates[i].push_back(rate(slice, per_batch, batches[i]));
  std::vector<double> medians;
  for (const auto& r : rates) medians.push_back(median(r));
  return medians;
}

std::vector<Eigen::VectorXd> random_actions(int count, int dim, uint64_t seed) {
  surf::Rng rng(seed);
  std::vector<Eigen::VectorXd> actions(count, Eigen::VectorXd(dim));
  for (auto& a : actions)
    for (int i = 0; i < dim; ++i) a[i] = rng.uniform(-1.0, 1.0);
  return actions;
}

constexpr int kBatch = 50;  // control steps per timed batch

// Control steps through the Task interface with random actions, resetting (new seed) at the end of episodes.
class EnvLoop {
 public:
  EnvLoop(surf::Task& task, const std::vector<Eigen::VectorXd>& actions) : task_(task), actions_(actions) {
    task_.reset(episode_);
  }
  void batch() {
    for (int i = 0; i < kBatch; ++i)
      if (task_.step(actions_[k_++ % actions_.size()]).done()) task_.reset(++episode_);
  }

 private:
  surf::Task& task_;
  const std::vector<Eigen::VectorXd>& actions_;
  uint64_t episode_ = 0;
  size_t k_ = 0;
};

// The same physics without the interface, on its own mjData of the task's model: ctrl <- action, then
// `substeps` mj_step calls; episodes of the same length restart from the task's initial state.
class RawLoop {
 public:
  RawLoop(surf::MujocoTask& task, const std::vector<Eigen::VectorXd>& actions)
      : m_(task.model()),
        d_(mj_makeData(m_)),
        actions_(actions),
        substeps_(task.spec().substeps),
        length_(task.spec().episode_length) {
    task.reset(0);
    start_ = task.save_state();
    mocap_driven_ = dynamic_cast<surf::MetaworldTask*>(&task) != nullptr;
    restart();
  }
  void batch() {
    for (int i = 0; i < kBatch; ++i) {
      const Eigen::VectorXd& a = actions_[k_++ % actions_.size()];
      if (mocap_driven_) {
        // The Meta-world action: mocap step (clipped to the mocap box) and the gripper servo pair.
        const Eigen::Vector3d lo = surf::MetaworldTask::mocap_low(), hi = surf::MetaworldTask::mocap_high();
        for (int j = 0; j < 3; ++j)
          d_->mocap_pos[j] = std::clamp(d_->mocap_pos[j] + a[j] * surf::MetaworldTask::kActionScale, lo[j], hi[j]);
        d_->ctrl[0] = a[3];
        d_->ctrl[1] = -a[3];
      } else {
        for (int j = 0; j < m_->nu; ++j) d_->ctrl[j] = a[j];
      }
      for (int s = 0; s < substeps_; ++s) mj_step(m_, d_.get());
      if (++t_ == length_) restart();
    }
  }

 private:
  void restart() {
    t_ = 0;
    mj_resetData(m_, d_.get());
    std::copy(start_.qpos.begin(), start_.qpos.end(), d_->qpos);
    std::copy(start_.qvel.begin(), start_.qvel.end(), d_->qvel);
    std::copy(start_.act.begin(), start_.act.end(), d_->act);
    std::copy(start_.mocap_pos.begin(), start_.mocap_pos.end(), d_->mocap_pos);
    std::copy(start_.mocap_quat.begin(), start_.mocap_quat.end(), d_->mocap_quat);
    mj_forward(m_, d_.get());
  }
  const mjModel* m_;
  surf::MjDataPtr d_;
  const std::vector<Eigen::VectorXd>& actions_;
  int substeps_, length_;
  surf::SimState start_;
  size_t k_ = 0;
  int t_ = 0;
  bool mocap_driven_ = false;
};

#if SURF_BENCH_HAS_RENDER
double render_fps(surf::Task& task, const std::vector<Eigen::VectorXd>& actions, int size, double seconds,
                  const std::string& camera = "side") {
  surf::RenderOptions options;
  options.width = options.height = size;
  options.camera = camera;
  surf::Renderer renderer(task, options);
  std::vector<surf::SimState> states;
  task.reset(1);
  for (int t = 0; t < 100; ++t) {
    if (task.step(actions[t % actions.size()]).done()) task.reset(2 + t);
    states.push_back(task.save_state());
  }
  size_t k = 0;
  return interleaved(seconds, 5, {[&] {
                       for (int i = 0; i < 5; ++i) renderer.render(states[k++ % states.size()]);
                     }})[0];
}

// Agent steps/s of the pixel observation wrapper with its defaults (84x84, action repeat 2, 3-frame stack).
double pixel_agent_steps_per_s(const std::string& name, const std::vector<Eigen::VectorXd>& actions, double seconds) {
  surf::PixelTask pixels(name);
  uint64_t episode = 0;
  size_t k = 0;
  pixels.reset(episode);
  return interleaved(seconds, 5, {[&] {
                       for (int i = 0; i < 5; ++i)
                         if (pixels.step(actions[k++ % actions.size()]).done()) pixels.reset(++episode);
                     }})[0];
}
#endif

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o = parse(argc, argv);
    if (o.tasks.empty()) o.tasks = surf::task_names();
#if !SURF_BENCH_HAS_RENDER
    o.render = false;
    o.pixels = false;
#endif
    std::vector<Record> records;
    std::vector<std::string> pixel_lines;
    std::printf("%-16s %9s %14s %14s %8s %12s\n", "task", "substeps", "env steps/s", "mj_step ctl/s",
                "env/raw", o.render ? ("render fps " + std::to_string(o.size)).c_str() : "render fps");
    for (const auto& name : o.tasks) {
      auto task = surf::make_task(name);
      auto& mj = dynamic_cast<surf::MujocoTask&>(*task);
      const auto actions = random_actions(4096, task->spec().action_dim, 7);
      EnvLoop env_loop(*task, actions);
      RawLoop raw_loop(mj, actions);
      const auto rates =
          interleaved(2 * o.seconds, kBatch, {[&] { env_loop.batch(); }, [&] { raw_loop.batch(); }});
      const double env = rates[0], raw = rates[1];
      records.push_back({"env_steps_per_s/" + name, env, "steps/s"});
      records.push_back({"mj_step_per_s/" + name, raw, "steps/s"});
      double fps = 0;
#if SURF_BENCH_HAS_RENDER
      if (o.render) {
        fps = render_fps(*task, actions, o.size, o.seconds);
        records.push_back({"render_fps/" + name + "/" + std::to_string(o.size), fps, "frames/s"});
      }
      if (o.pixels && name.rfind("mw-", 0) != 0) {
        const double pixel_fps = render_fps(*task, actions, 84, o.seconds, surf::pixel_camera(name));
        const double agent = pixel_agent_steps_per_s(name, actions, o.seconds);
        records.push_back({"pixel_render_fps/" + name, pixel_fps, "frames/s"});
        records.push_back({"pixel_agent_steps_per_s/" + name, agent, "steps/s"});
        char line[160];
        std::snprintf(line, sizeof(line), "%-16s %-8s %18.0f %22.0f", name.c_str(), surf::pixel_camera(name).c_str(),
                      pixel_fps, agent);
        pixel_lines.push_back(line);
      }
#endif
      std::printf("%-16s %9d %14.0f %14.0f %8.3f %12s\n", name.c_str(), task->spec().substeps, env, raw,
                  env / raw, o.render ? std::to_string(static_cast<int>(fps + 0.5)).c_str() : "-");
      std::fflush(stdout);
    }
    if (!pixel_lines.empty()) {
      std::printf("\n%-16s %-8s %18s %22s\n", "task", "camera", "pixel render fps", "pixel agent steps/s");
      for (const auto& line : pixel_lines) std::printf("%s\n", line.c_str());
    }
    const bool any_metaworld =
        std::any_of(o.tasks.begin(), o.tasks.end(), [](const std::string& n) { return n.rfind("mw-", 0) == 0; });
    if (o.success_episodes > 0 && any_metaworld) {  // a header without rows when no mw task was asked for
      std::printf("\n%-16s %10s %10s   (%d randomised episodes each, seeds 1000..)\n", "task", "scripted", "random",
                  o.success_episodes);
      for (const auto& name : o.tasks) {
        if (name.rfind("mw-", 0) != 0) continue;
        const auto scripted = surf::measure_success(name, surf::MetaworldPolicy::kScripted, o.success_episodes, 1000);
        const auto random = surf::measure_success(name, surf::MetaworldPolicy::kRandom, o.success_episodes, 1000);
        records.push_back({"scripted_success/" + name, scripted.rate(), "fraction"});
        records.push_back({"random_success/" + name, random.rate(), "fraction"});
        std::printf("%-16s %10.2f %10.2f\n", name.c_str(), scripted.rate(), random.rate());
        std::fflush(stdout);
      }
    }
    std::printf(
        "(steps/s = control steps per second, one thread; mj_step ctl/s = the same physics as substeps raw "
        "mj_step calls)\n");
    if (!o.json.empty()) surf::bench::write_json(o.json, records);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surf_bench_tasks: %s\n", e.what());
    return 1;
  }
}
