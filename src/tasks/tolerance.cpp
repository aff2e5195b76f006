#include "surf/tasks/tolerance.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace surf {

double tolerance(double x, double lower, double upper, double margin, ToleranceSigmoid sigmoid,
                 double value_at_margin) {
  if (!(lower <= upper)) throw std::invalid_argument("tolerance: lower bound above upper bound");
  if (!(margin >= 0.0)) throw std::invalid_argument("tolerance: margin must be >= 0, got " + std::to_string(margin));
  if (std::isnan(x)) return 0.0;  // a NaN state is never "inside"; the caller reports the divergence
  if (x >= lower && x <= upper) return 1.0;
  if (margin == 0.0) return 0.0;
  // As dm_control: the gaussian needs value_at_margin in (0, 1), the linear sigmoid allows 0.
  const bool linear = sigmoid == ToleranceSigmoid::kLinear;
  if (!(value_at_margin < 1.0 && (linear ? value_at_margin >= 0.0 : value_at_margin > 0.0)))
    throw std::invalid_argument("tolerance: value_at_margin out of range for this sigmoid");
  const double d = (x < lower ? lower - x : x - upper) / margin;
  switch (sigmoid) {
    case ToleranceSigmoid::kGaussian: {
      const double scale = std::sqrt(-2.0 * std::log(value_at_margin));
      return std::exp(-0.5 * (d * scale) * (d * scale));
    }
    case ToleranceSigmoid::kLongTail: {
      const double scale = std::sqrt(1.0 / value_at_margin - 1.0);
      return 1.0 / ((d * scale) * (d * scale) + 1.0);
    }
    case ToleranceSigmoid::kLinear: {
      const double scaled = d * (1.0 - value_at_margin);
      return scaled < 1.0 ? 1.0 - scaled : 0.0;
    }
  }
  return 0.0;
}

}  // namespace surf
