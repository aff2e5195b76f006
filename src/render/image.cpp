#include "surf/render/image.h"

#include <png.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "surf/common/check.h"

namespace surf {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// libpng reports errors through a callback; turning them into exceptions needs its longjmp, so keep the
// png structs in small RAII holders and check setjmp in the functions that call libpng.
struct PngWriter {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngWriter() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};
struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngReader() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

void require_consistent(const Image& image) {
  require(image.width > 0 && image.height > 0,
          str("image must not be empty, got ", image.width, "x", image.height));
  require(image.rgb.size() == static_cast<size_t>(image.width) * image.height * 3,
          str("image of ", image.width, "x", image.height, " needs ",
              static_cast<size_t>(image.width) * image.height * 3, " bytes, has ", image.rgb.size()));
}

}  // namespace

Image::Image(int w, int h) : width(w), height(h) {
  require(w > 0 && h > 0, str("image size must be at least 1x1, got ", w, "x", h));
  rgb.assign(static_cast<size_t>(w) * h * 3, 0);
}

void write_png(const std::string& path, const Image& image) {
  require_consistent(image);
  FilePtr file(std::fopen(path.c_str(), "wb"));
  if (!file) throw std::runtime_error(str("write_png: cannot open '", path, "' for writing"));
  PngWriter w;
  w.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (w.png) w.info = png_create_info_struct(w.png);
  if (!w.png || !w.info) throw std::runtime_error("write_png: libpng could not allocate its structures");
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y)
    rows[y] = const_cast<png_bytep>(image.rgb.data() + static_cast<size_t>(y) * image.width * 3);
  if (setjmp(png_jmpbuf(w.png)))
    throw std::runtime_error(str("write_png: libpng failed writing '", path, "'"));
  png_init_io(w.png, file.get());
  png_set_IHDR(w.png, w.info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(w.png, 3);  // fast: these are previews, not archives
  png_write_info(w.png, w.info);
  png_write_image(w.png, rows.data());
  png_write_end(w.png, nullptr);
  if (std::fflush(file.get()) != 0) throw std::runtime_error(str("write_png: could not write '", path, "'"));
}

Image read_png(const std::string& path) {
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) throw std::runtime_error(str("read_png: cannot open '", path, "'"));
  png_byte signature[8] = {};
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0)
    throw std::runtime_error(str("read_png: '", path, "' is not a PNG file"));
  PngReader r;
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (r.png) r.info = png_create_info_struct(r.png);
  if (!r.png || !r.info) throw std::runtime_error("read_png: libpng could not allocate its structures");
  Image image;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(r.png))) throw std::runtime_error(str("read_png: '", path, "' is corrupt"));
  png_init_io(r.png, file.get());
  png_set_sig_bytes(r.png, 8);
  png_read_info(r.png, r.info);
  // Normalise every PNG flavour to 8-bit RGB.
  const png_byte color = png_get_color_type(r.png, r.info);
  if (png_get_bit_depth(r.png, r.info) == 16) png_set_strip_16(r.png);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
  if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA) {
    png_set_expand_gray_1_2_4_to_8(r.png);
    png_set_gray_to_rgb(r.png);
  }
  if (color & PNG_COLOR_MASK_ALPHA) png_set_strip_alpha(r.png);
  png_read_update_info(r.png, r.info);
  const int width = static_cast<int>(png_get_image_width(r.png, r.info));
  const int height = static_cast<int>(png_get_image_height(r.png, r.info));
  if (png_get_rowbytes(r.png, r.info) != static_cast<size_t>(width) * 3)
    throw std::runtime_error(str("read_png: '", path, "' did not convert to 8-bit RGB"));
  image = Image(width, height);
  rows.resize(height);
  for (int y = 0; y < height; ++y) rows[y] = image.rgb.data() + static_cast<size_t>(y) * width * 3;
  png_read_image(r.png, rows.data());
  png_read_end(r.png, nullptr);
  return image;
}

Image tile_images(const std::vector<Image>& frames, int columns) {
  require(!frames.empty(), "tile_images: no frames");
  require(columns >= 1, str("tile_images: columns must be >= 1, got ", columns));
  const int w = frames[0].width, h = frames[0].height;
  for (size_t i = 0; i < frames.size(); ++i) {
    require_consistent(frames[i]);
    require(frames[i].width == w && frames[i].height == h,
            str("tile_images: frame ", i, " is ", frames[i].width, "x", frames[i].height, ", frame 0 is ", w,
                "x", h));
  }
  const int n = static_cast<int>(frames.size());
  const int cols = std::min(columns, n);
  const int rows = (n + cols - 1) / cols;
  Image out(w * cols, h * rows);
  for (int i = 0; i < n; ++i) {
    const int x0 = (i % cols) * w, y0 = (i / cols) * h;
    for (int y = 0; y < h; ++y)
      std::copy_n(frames[i].rgb.data() + static_cast<size_t>(y) * w * 3, static_cast<size_t>(w) * 3,
                  out.rgb.data() + (static_cast<size_t>(y0 + y) * out.width + x0) * 3);
  }
  return out;
}

}  // namespace surf
