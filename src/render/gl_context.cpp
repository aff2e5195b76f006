#include "render/gl_context.h"

#include <GL/osmesa.h>

#include <stdexcept>

#include "surf/common/check.h"

namespace surf {

GlContext::GlContext(int width, int height) : width_(width), height_(height) {
  context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (context_ == nullptr)
    throw std::runtime_error(
        "OSMesaCreateContextExt(RGBA, depth 24, stencil 8, accum 8) failed: is Mesa's libOSMesa (libosmesa6) "
        "installed and working?");
  buffer_.assign(static_cast<size_t>(width) * height * 4, 0);
  try {
    make_current();
  } catch (...) {
    OSMesaDestroyContext(context_);
    throw;
  }
}

GlContext::~GlContext() {
  release();
  OSMesaDestroyContext(context_);
}

void GlContext::release() {
  if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
}

void GlContext::make_current() {
  if (OSMesaGetCurrentContext() == context_) return;
  if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw std::runtime_error(str("OSMesaMakeCurrent failed for a ", width_, "x", height_, " buffer"));
}

int GlContext::max_size() {
  GLint w = 0, h = 0;
  OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &w);
  OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &h);
  return static_cast<int>(w < h ? w : h);
}

}  // namespace surf
