// Test helpers: a plain double-precision convolution / DrQ-v2 encoder + trunk (naive loops, written from the
// definitions) that the oneDNN layers are checked against, and central finite differences over its inputs.
#pragma once

#include <cmath>
#include <functional>
#include <vector>

#include "surf/nn/conv2d.h"
#include "surf/nn/tensor.h"

namespace surf::nn::test {

using Vec = std::vector<double>;

inline Vec to_vec(const Matrix& m) { return Vec(m.data(), m.data() + m.size()); }

// out[n][o][i][j] = b[o] + sum_{c,u,v} w[o][c][u][v] x[n][c][i s + u][j s + v], then ReLU if asked.
inline Vec conv_reference(const Conv2dSpec& s, int64_t batch, const Vec& x, const Vec& w, const Vec& b) {
  const int oh = s.out_height(), ow = s.out_width(), k = s.kernel;
  Vec out(static_cast<size_t>(batch * s.output_size()));
  for (int64_t n = 0; n < batch; ++n)
    for (int o = 0; o < s.out_channels; ++o)
      for (int i = 0; i < oh; ++i)
        for (int j = 0; j < ow; ++j) {
          double acc = b[o];
          for (int c = 0; c < s.in_channels; ++c)
            for (int u = 0; u < k; ++u)
              for (int v = 0; v < k; ++v) {
                const double xv = x[((n * s.in_channels + c) * s.height + i * s.stride + u) * s.width + j * s.stride + v];
                acc += w[((o * s.in_channels + c) * k + u) * k + v] * xv;
              }
          if (s.relu && acc < 0) acc = 0;
          out[((n * s.out_channels + o) * oh + i) * ow + j] = acc;
        }
  return out;
}

// Central differences of f with respect to every entry of `v` (restored afterwards).
inline Vec numeric_gradient(const std::function<double()>& f, Vec& v, double h = 1e-6) {
  Vec g(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const double saved = v[i];
    v[i] = saved + h;
    const double up = f();
    v[i] = saved - h;
    const double down = f();
    v[i] = saved;
    g[i] = (up - down) / (2 * h);
  }
  return g;
}

// max |a - b| / max(floor, max |b|): the error relative to the gradient's overall scale.
inline double relative_error(const Vec& a, const Vec& b, double floor = 1e-3) {
  double err = 0, scale = floor;
  for (size_t i = 0; i < a.size(); ++i) {
    err = std::max(err, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return err / scale;
}

inline double dot(const Vec& a, const Vec& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace surf::nn::test
