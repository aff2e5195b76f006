// Random shift: the output is the replicate-padded image's H x W crop at the drawn offset (padded image built
// here independently), offset (pad, pad) and pad 0 are the identity, offsets cover {0..2 pad}^2 uniformly
// enough, draws are fixed by the seed, bad arguments are errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "surf/nn/random_shift.h"

namespace surf::nn {
namespace {

std::vector<uint8_t> random_images(const ShiftShape& s, Rng& rng) {
  std::vector<uint8_t> v(static_cast<size_t>(s.batch * s.image_size()));
  for (uint8_t& x : v) x = static_cast<uint8_t>(rng.integer(0, 255));
  return v;
}

// The padded image of one channel, (H + 2 pad) x (W + 2 pad), edge pixels replicated.
std::vector<uint8_t> pad_channel(const uint8_t* src, int h, int w, int pad) {
  const int ph = h + 2 * pad, pw = w + 2 * pad;
  std::vector<uint8_t> out(static_cast<size_t>(ph * pw));
  for (int i = 0; i < ph; ++i)
    for (int j = 0; j < pw; ++j) {
      const int si = std::min(std::max(i - pad, 0), h - 1), sj = std::min(std::max(j - pad, 0), w - 1);
      out[i * pw + j] = src[si * w + sj];
    }
  return out;
}

TEST(RandomShiftTest, OutputIsTheCropOfThePaddedImage) {
  for (int pad : {4, 1, 6}) {
    ShiftShape s{5, 3, 12, 10};  // non-square
    Rng rng(3);
    const std::vector<uint8_t> in = random_images(s, rng);
    std::vector<uint8_t> out(in.size());
    Rng draws(11);
    const std::vector<ShiftOffset> offsets = random_shift(in.data(), out.data(), s, pad, draws);
    ASSERT_EQ(offsets.size(), 5u);
    for (int64_t b = 0; b < s.batch; ++b) {
      for (int c = 0; c < s.channels; ++c) {
        const int64_t base = b * s.image_size() + c * s.height * s.width;
        const std::vector<uint8_t> padded = pad_channel(in.data() + base, s.height, s.width, pad);
        const int pw = s.width + 2 * pad;
        for (int i = 0; i < s.height; ++i)
          for (int j = 0; j < s.width; ++j)
            ASSERT_EQ(out[base + i * s.width + j], padded[(i + offsets[b].y) * pw + j + offsets[b].x])
                << "pad " << pad << " sample " << b << " channel " << c << " at " << i << "," << j;
      }
    }
  }
}

TEST(RandomShiftTest, ZeroShiftIsTheIdentity) {
  ShiftShape s{3, 9, 84, 84};
  Rng rng(1);
  const std::vector<uint8_t> in = random_images(s, rng);
  std::vector<uint8_t> out(in.size());
  shift_crop(in.data(), out.data(), s, 4, std::vector<ShiftOffset>(3, ShiftOffset{4, 4}));
  EXPECT_EQ(out, in);
  Rng draws(2);
  random_shift(in.data(), out.data(), s, 0, draws);
  EXPECT_EQ(out, in);
  // A real shift moves pixels: offset (0, 0) puts the top-left pixel's replica at (pad, pad).
  shift_crop(in.data(), out.data(), s, 4, std::vector<ShiftOffset>(3, ShiftOffset{0, 0}));
  EXPECT_NE(out, in);
  EXPECT_EQ(out[4 * 84 + 4], in[0]);
  EXPECT_EQ(out[0], in[0]);
}

TEST(RandomShiftTest, DeterministicBySeedAndCoversAllOffsets) {
  Rng a(7), b(7), c(8);
  const auto oa = draw_shift_offsets(4000, 4, a), ob = draw_shift_offsets(4000, 4, b),
             oc = draw_shift_offsets(4000, 4, c);
  EXPECT_EQ(oa, ob);
  EXPECT_NE(oa, oc);
  std::vector<int> counts(81, 0);
  std::set<int> xs, ys;
  for (const ShiftOffset& o : oa) {
    ASSERT_GE(o.x, 0);
    ASSERT_LE(o.x, 8);
    ASSERT_GE(o.y, 0);
    ASSERT_LE(o.y, 8);
    ++counts[o.y * 9 + o.x];
  }
  // 4000 draws over 81 cells: about 49 each; every cell is hit and none is wildly off.
  EXPECT_GT(*std::min_element(counts.begin(), counts.end()), 15);
  EXPECT_LT(*std::max_element(counts.begin(), counts.end()), 95);
  // The same seed shifts images identically.
  ShiftShape s{4, 3, 16, 16};
  Rng data(1);
  const std::vector<uint8_t> in = random_images(s, data);
  std::vector<uint8_t> out1(in.size()), out2(in.size());
  Rng r1(5), r2(5);
  random_shift(in.data(), out1.data(), s, 4, r1);
  random_shift(in.data(), out2.data(), s, 4, r2);
  EXPECT_EQ(out1, out2);
}

TEST(RandomShiftTest, BadArgumentsAreErrors) {
  ShiftShape s{2, 3, 8, 8};
  std::vector<uint8_t> in(static_cast<size_t>(s.batch * s.image_size())), out(in.size());
  const std::vector<ShiftOffset> ok(2, ShiftOffset{1, 1});
  EXPECT_THROW(shift_crop(in.data(), out.data(), s, 4, std::vector<ShiftOffset>(1)), std::invalid_argument);
  EXPECT_THROW(shift_crop(in.data(), out.data(), s, 4, {ShiftOffset{9, 0}, ShiftOffset{0, 0}}), std::invalid_argument);
  EXPECT_THROW(shift_crop(in.data(), out.data(), s, -1, ok), std::invalid_argument);
  EXPECT_THROW(shift_crop(in.data(), in.data(), s, 4, ok), std::invalid_argument);
  EXPECT_THROW(shift_crop(in.data(), out.data(), ShiftShape{2, 0, 8, 8}, 4, ok), std::invalid_argument);
  EXPECT_THROW(shift_crop(nullptr, out.data(), s, 4, ok), std::invalid_argument);
}

}  // namespace
}  // namespace surf::nn
