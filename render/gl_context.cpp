// OSMesa stays behind this file (STYLE.md, point 10). Mesa removed OSMesa in 25.1; an EGL
// surfaceless context (EGL_MESA_platform_surfaceless) replaces this file and one CMake line.
//
// The library is opened with dlopen when the first context is made, not linked: libOSMesa pulls
// in libLLVM (about 43 MB resident), which a run that renders nothing should not carry. Its
// header is read for the context attributes only; its functions come through dlsym, and GL's
// through OSMesaGetProcAddress into the table of gl.hpp.
#include "render/gl_context.hpp"

#include "core/error.hpp"

#include <GL/osmesa.h>  // brings GL/gl.h's prototypes: this file does not include render/gl.hpp
#include <dlfcn.h>
#include <fmt/format.h>

#include <mutex>
#include <vector>

namespace slosh::render {

// From render/gl.hpp (gl_load.cpp).
void load_gl_functions(void* (*lookup)(const char* name));
std::string gl_description();

namespace {

// Debian 12's libosmesa6 installs the library under this soname; the unversioned name is the
// development link, present where libosmesa6-dev is.
constexpr const char* kOsmesaLibraries[] = {"libOSMesa.so.8", "libOSMesa.so"};

struct Osmesa {
  using CreateContextAttribs = OSMesaContext (*)(const int*, OSMesaContext);
  using DestroyContext = void (*)(OSMesaContext);
  using MakeCurrent = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
  using GetProcAddress = OSMESAproc (*)(const char*);
  CreateContextAttribs create = nullptr;
  DestroyContext destroy = nullptr;
  MakeCurrent make_current = nullptr;
  GetProcAddress get_proc = nullptr;
};

// Opened once and never closed: LLVM does not support being unloaded.
const Osmesa& osmesa() {
  static Osmesa api;
  static std::once_flag once;
  static std::string failure;
  std::call_once(once, [] {
    void* library = nullptr;
    std::string tried;
    for (const char* name : kOsmesaLibraries) {
      library = dlopen(name, RTLD_NOW | RTLD_LOCAL);
      if (library != nullptr) break;
      const char* why = dlerror();
      tried += fmt::format("{}{}: {}", tried.empty() ? "" : "; ", name, why ? why : "not found");
    }
    if (library == nullptr) {
      failure = fmt::format("cannot open OSMesa ({}); install libosmesa6 from Debian 12's Mesa (tools/install-deps.sh does)", tried);
      return;
    }
    auto symbol = [&](const char* name) {
      void* f = dlsym(library, name);
      if (f == nullptr && failure.empty()) failure = fmt::format("the OSMesa library has no {}", name);
      return f;
    };
    api.create = reinterpret_cast<Osmesa::CreateContextAttribs>(symbol("OSMesaCreateContextAttribs"));
    api.destroy = reinterpret_cast<Osmesa::DestroyContext>(symbol("OSMesaDestroyContext"));
    api.make_current = reinterpret_cast<Osmesa::MakeCurrent>(symbol("OSMesaMakeCurrent"));
    api.get_proc = reinterpret_cast<Osmesa::GetProcAddress>(symbol("OSMesaGetProcAddress"));
  });
  if (!failure.empty()) throw InputError(failure);
  return api;
}

void* gl_lookup(const char* name) { return reinterpret_cast<void*>(osmesa().get_proc(name)); }

}  // namespace

struct GlContext::Impl {
  OSMesaContext context = nullptr;
  // OSMesa needs a colour buffer to make the context current; everything is drawn into
  // framebuffer objects, so a small one does.
  std::vector<unsigned char> buffer = std::vector<unsigned char>(16 * 16 * 4);
};

GlContext::GlContext() : impl_(std::make_unique<Impl>()) {
  const Osmesa& api = osmesa();
  const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                            OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                            OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
  impl_->context = api.create(attributes, nullptr);
  if (impl_->context == nullptr)
    throw InputError("OSMesa cannot create an OpenGL 4.5 core context (install libosmesa6 from Debian 12's Mesa, "
                     "which provides llvmpipe)");
  make_current();
  // OSMesa's entry points are the same for every context: one lookup serves them all.
  static std::once_flag loaded;
  std::call_once(loaded, [] { load_gl_functions(gl_lookup); });
}

GlContext::~GlContext() {
  if (impl_->context != nullptr) osmesa().destroy(impl_->context);
}

void GlContext::make_current() {
  if (!osmesa().make_current(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, 16, 16))
    throw InputError("OSMesa cannot make its context current");
}

std::string GlContext::description() const { return gl_description(); }

}  // namespace slosh::render
