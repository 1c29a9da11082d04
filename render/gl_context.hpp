#pragma once
// A headless OpenGL 4.5 core context, current on the calling thread for its lifetime. The passes
// render into their own framebuffers; the context has no window and needs no X server or GPU.
#include <memory>
#include <string>

namespace slosh::render {

class GlContext {
 public:
  GlContext();  // InputError when no headless context can be created
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  void make_current();
  std::string description() const;  // "4.5 (Core Profile) Mesa 22.3.6, llvmpipe (...)"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace slosh::render
