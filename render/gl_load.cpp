#include "render/gl.hpp"

#include "core/error.hpp"

#include <fmt/format.h>

namespace slosh::render {

#define SLOSH_GL_DEFINE(type, name) type name = nullptr;
SLOSH_GL_FUNCTIONS(SLOSH_GL_DEFINE)
#undef SLOSH_GL_DEFINE

void load_gl_functions(void* (*lookup)(const char* name)) {
#define SLOSH_GL_LOAD(type, name)                                                                                \
  name = reinterpret_cast<type>(lookup(#name));                                                                \
  if (name == nullptr)                                                                                         \
    throw InputError(fmt::format("the OpenGL library does not provide {} (install libosmesa6 from Debian 12's " \
                                 "Mesa, which provides an OpenGL 4.5 core context)", #name));
  SLOSH_GL_FUNCTIONS(SLOSH_GL_LOAD)
#undef SLOSH_GL_LOAD
}

std::string gl_description() {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return fmt::format("{}, {}", version ? version : "?", renderer ? renderer : "?");
}

}  // namespace slosh::render
