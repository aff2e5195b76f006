// RGB images as the renderer produces them, and their PNG files (docs/rendering.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace surf {

// An 8-bit RGB image, rows top to bottom, pixels left to right, 3 bytes per pixel (r, g, b).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3 bytes

  Image() = default;
  // A black image of the given size; throws std::invalid_argument unless width, height >= 1.
  Image(int width, int height);

  bool empty() const { return width == 0 || height == 0; }
  // Channel c (0 r, 1 g, 2 b) of pixel (x, y), y = 0 the top row. Unchecked.
  std::uint8_t at(int x, int y, int c) const { return rgb[(static_cast<size_t>(y) * width + x) * 3 + c]; }
  std::uint8_t& at(int x, int y, int c) { return rgb[(static_cast<size_t>(y) * width + x) * 3 + c]; }
};

// Writes `image` as an 8-bit RGB PNG. Throws std::invalid_argument for an empty or inconsistent image,
// std::runtime_error (naming the path) when the file cannot be written.
void write_png(const std::string& path, const Image& image);

// Reads a PNG (any bit depth / colour type; converted to 8-bit RGB, alpha dropped). Throws std::runtime_error
// naming the path when the file is missing or not a PNG.
Image read_png(const std::string& path);

// Tiles equally sized frames into one image, `columns` per row, left to right then top to bottom (an
// "animated strip" that can be looked at in any image viewer). Unused cells at the end are black.
// Throws std::invalid_argument for no frames, columns < 1 or frames of different sizes.
Image tile_images(const std::vector<Image>& frames, int columns);

}  // namespace surf
