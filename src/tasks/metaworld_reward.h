// Internal: the reward building blocks of Meta-world v2 (spec/metaworld-figures.md §3).
#pragma once

#include <Eigen/Core>

namespace surf {

// tolerance(x; [lo, hi], margin) with the long_tail sigmoid and value 0.1 at one margin: 1 / (9 d^2 + 1).
double long_tail(double x, double lo, double hi, double margin);

// Hamacher product ab / (a + b - ab), 0 when the denominator is 0. Inputs in [0, 1].
double hamacher(double a, double b);

// Meta-world's generic caging reward C(a, p_obj; r_obj, t_pad, t_xz, high_density) (used by hammer).
struct CagingInputs {
  double grip_action = 0.0;          // a[3]
  Eigen::Vector3d object;            // p_obj
  Eigen::Vector3d object_init;       // o0
  Eigen::Vector3d tcp, tcp_init;     // current TCP and init_tcp
  Eigen::Vector3d left_pad, right_pad;
  double object_reach_radius = 0.0;  // r_obj
  double pad_success_thresh = 0.0;   // t_pad
  double xz_thresh = 0.0;            // t_xz
  bool high_density = false;
};
double gripper_caging_reward(const CagingInputs& in);

}  // namespace surf
