#include "surf/nn/random_shift.h"

#include <algorithm>
#include <cstring>

#include "surf/common/check.h"

namespace surf::nn {

void ShiftShape::validate() const {
  require(batch > 0 && channels > 0 && height > 0 && width > 0,
          str("random shift: bad shape batch ", batch, ", ", channels, "x", height, "x", width));
}

std::vector<ShiftOffset> draw_shift_offsets(int64_t batch, int pad, Rng& rng) {
  require(batch >= 0, str("random shift: batch must be >= 0, got ", batch));
  require(pad >= 0, str("random shift: pad must be >= 0, got ", pad));
  std::vector<ShiftOffset> offsets(static_cast<size_t>(batch));
  for (ShiftOffset& o : offsets) {
    o.x = static_cast<int>(rng.integer(0, 2 * pad));
    o.y = static_cast<int>(rng.integer(0, 2 * pad));
  }
  return offsets;
}

void shift_crop(const uint8_t* in, uint8_t* out, const ShiftShape& shape, int pad,
                const std::vector<ShiftOffset>& offsets) {
  shape.validate();
  require(in != nullptr && out != nullptr, "random shift: null buffer");
  require(pad >= 0, str("random shift: pad must be >= 0, got ", pad));
  require(static_cast<int64_t>(offsets.size()) == shape.batch,
          str("random shift: ", offsets.size(), " offsets for a batch of ", shape.batch));
  const int64_t image = shape.image_size();
  require(in + shape.batch * image <= out || out + shape.batch * image <= in,
          "random shift: input and output overlap");
  const int h = shape.height, w = shape.width;
  std::vector<int> columns(static_cast<size_t>(w));
  for (int64_t b = 0; b < shape.batch; ++b) {
    const ShiftOffset o = offsets[static_cast<size_t>(b)];
    require(o.x >= 0 && o.x <= 2 * pad && o.y >= 0 && o.y <= 2 * pad,
            str("random shift: offset (", o.x, ", ", o.y, ") of sample ", b, " outside [0, ", 2 * pad, "]"));
    const int dx = o.x - pad, dy = o.y - pad;
    for (int j = 0; j < w; ++j) columns[static_cast<size_t>(j)] = std::clamp(j + dx, 0, w - 1);
    // The interior of a row is one contiguous copy; only the replicated edge columns need the clamp.
    const int first = std::clamp(-dx, 0, w), last = std::clamp(w - dx, 0, w);  // j in [first, last) is interior
    for (int c = 0; c < shape.channels; ++c) {
      const uint8_t* src = in + b * image + static_cast<int64_t>(c) * h * w;
      uint8_t* dst = out + b * image + static_cast<int64_t>(c) * h * w;
      for (int i = 0; i < h; ++i) {
        const uint8_t* row = src + static_cast<int64_t>(std::clamp(i + dy, 0, h - 1)) * w;
        uint8_t* o_row = dst + static_cast<int64_t>(i) * w;
        for (int j = 0; j < first; ++j) o_row[j] = row[columns[static_cast<size_t>(j)]];
        if (last > first) std::memcpy(o_row + first, row + first + dx, static_cast<size_t>(last - first));
        for (int j = std::max(first, last); j < w; ++j) o_row[j] = row[columns[static_cast<size_t>(j)]];
      }
    }
  }
}

std::vector<ShiftOffset> random_shift(const uint8_t* in, uint8_t* out, const ShiftShape& shape, int pad, Rng& rng) {
  shape.validate();
  std::vector<ShiftOffset> offsets = draw_shift_offsets(shape.batch, pad, rng);
  shift_crop(in, out, shape, pad, offsets);
  return offsets;
}

}  // namespace surf::nn
