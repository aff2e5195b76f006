// Internal: one OSMesa (software GL, no display needed) context with its own small colour buffer.
#pragma once

#include <vector>

// Keep GL types out of the header: the context handle is an opaque pointer.
struct osmesa_context;

namespace surf {

class GlContext {
 public:
  // Creates an RGBA context with 24 depth and 8 stencil bits and a width x height default buffer, and makes
  // it current. Throws std::runtime_error when OSMesa cannot create or bind it.
  GlContext(int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread; throws std::runtime_error on failure.
  void make_current();
  // Leaves the calling thread without a current context if this one is current (so that another thread may
  // take it: a GL context must not be current on two threads at once).
  void release();
  // The largest buffer side OSMesa supports (after make_current).
  static int max_size();

 private:
  osmesa_context* context_ = nullptr;
  std::vector<unsigned char> buffer_;
  int width_ = 0;
  int height_ = 0;
};

// Makes a context current for a scope and releases it at the end (also on exceptions).
class CurrentContext {
 public:
  explicit CurrentContext(GlContext& context) : context_(context) { context_.make_current(); }
  ~CurrentContext() { context_.release(); }
  CurrentContext(const CurrentContext&) = delete;
  CurrentContext& operator=(const CurrentContext&) = delete;

 private:
  GlContext& context_;
};

}  // namespace surf
