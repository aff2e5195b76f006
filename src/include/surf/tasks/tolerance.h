// DMControl's `rewards.tolerance`: a smooth indicator of x lying in [lower, upper] (spec/surf.md §9.1).
#pragma once

namespace surf {

// kLongTail: 1 / ((d k)^2 + 1), the heavy-tailed shape every Meta-world v2 reward term uses.
enum class ToleranceSigmoid { kGaussian, kLinear, kLongTail };

// 1 inside [lower, upper]; outside, decays with the distance to the nearest bound measured in units of
// `margin`, so that the value is exactly `value_at_margin` one margin away. margin == 0 gives a hard 0/1
// indicator. Throws std::invalid_argument for lower > upper, margin < 0 or value_at_margin outside
// (0, 1) (gaussian) / [0, 1) (linear).
double tolerance(double x, double lower, double upper, double margin = 0.0,
                 ToleranceSigmoid sigmoid = ToleranceSigmoid::kGaussian, double value_at_margin = 0.1);

}  // namespace surf
