// DrQ-v2's random-shift augmentation as the exact integer crop it amounts to: replicate-pad each image by
// `pad` pixels, then crop H x W at offset (x, y) in {0..2 pad}^2, drawn per sample and shared by all its
// channels: out(c, i, j) = in(c, clamp(i + y - pad, 0, H-1), clamp(j + x - pad, 0, W-1)).
// (DrQ-v2 does this with bilinear grid_sample at pixel centres, which is this crop up to float rounding.)
#pragma once

#include <cstdint>
#include <vector>

#include "surf/common/rng.h"

namespace surf::nn {

struct ShiftOffset {
  int x = 0, y = 0;  // column and row offset into the padded image, each in [0, 2 pad]
  bool operator==(const ShiftOffset& o) const { return x == o.x && y == o.y; }
};

struct ShiftShape {
  int64_t batch = 0;
  int channels = 0, height = 0, width = 0;
  int64_t image_size() const { return static_cast<int64_t>(channels) * height * width; }
  void validate() const;
};

// Per sample: x first, then y, each uniform in {0..2 pad} (DrQ-v2 draws both from one randint per sample).
std::vector<ShiftOffset> draw_shift_offsets(int64_t batch, int pad, Rng& rng);

// `in` and `out`: shape.batch images of C x H x W bytes each; must not overlap. Throws on a bad shape, a
// negative pad, a wrong number of offsets or an offset outside [0, 2 pad].
void shift_crop(const uint8_t* in, uint8_t* out, const ShiftShape& shape, int pad,
                const std::vector<ShiftOffset>& offsets);

// draw_shift_offsets + shift_crop; returns the offsets used. DrQ-v2: pad 4.
std::vector<ShiftOffset> random_shift(const uint8_t* in, uint8_t* out, const ShiftShape& shape, int pad, Rng& rng);

}  // namespace surf::nn
