// A Meta-world state renders with its own episode's object placement, which lives in the model (static body
// positions), whatever episode the renderer's model copy was taken in; and the side camera shows the scene.
#include <gtest/gtest.h>

#include "surf/render/renderer.h"
#include "tasks/metaworld_task.h"

namespace surf {
namespace test {
namespace {

double mean_abs_difference(const Image& a, const Image& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(static_cast<int>(a.rgb[i]) - static_cast<int>(b.rgb[i]));
  return sum / static_cast<double>(a.rgb.size());
}

TEST(RenderMetaworld, StatesRenderWithTheirOwnPlacement) {
  for (const char* name : {"mw-window-open", "mw-drawer-open"}) {
    const auto task = make_metaworld_task(name);
    RenderOptions options;
    options.width = options.height = 96;
    task->reset(1);
    const SimState first = task->save_state();
    Renderer early(*task, options);  // model copy with episode 1's placement
    task->reset(2);
    const SimState second = task->save_state();
    Renderer late(*task, options);  // model copy with episode 2's placement
    EXPECT_NE(first.userdata, second.userdata) << name;
    const Image a = early.render(second), b = late.render(second);
    EXPECT_EQ(a.rgb, b.rgb) << name << ": the placement of the rendered state must win";
    EXPECT_GT(mean_abs_difference(late.render(first), b), 0.05) << name << ": placements should look different";
  }
}

}  // namespace
}  // namespace test
}  // namespace surf
