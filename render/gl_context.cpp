// OSMesa stays behind this file (STYLE.md, point 10). Mesa removed OSMesa in 25.1; an EGL
// surfaceless context (EGL_MESA_platform_surfaceless) replaces this file and one CMake line.
#include "render/gl_context.hpp"

#include "core/error.hpp"

#include <GL/osmesa.h>

#include <vector>

namespace slosh::render {

struct GlContext::Impl {
  OSMesaContext context = nullptr;
  // OSMesa needs a colour buffer to make the context current; everything is drawn into
  // framebuffer objects, so a small one does.
  std::vector<unsigned char> buffer = std::vector<unsigned char>(16 * 16 * 4);
};

GlContext::GlContext() : impl_(std::make_unique<Impl>()) {
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                            OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                            OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
  impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
  if (impl_->context == nullptr)
    throw InputError("OSMesa cannot create an OpenGL 4.5 core context (install libosmesa6 from Debian 12's Mesa, "
                     "which provides llvmpipe)");
  make_current();
}

GlContext::~GlContext() {
  if (impl_->context != nullptr) OSMesaDestroyContext(impl_->context);
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, 16, 16))
    throw InputError("OSMesa cannot make its context current");
}

std::string GlContext::description() const {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return fmt::format("{}, {}", version ? version : "?", renderer ? renderer : "?");
}

}  // namespace slosh::render
