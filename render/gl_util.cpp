#include "render/gl_util.hpp"

#include "core/error.hpp"

#include <string>
#include <utility>

namespace slosh::render {
namespace {

GLuint compile(GLenum stage, const char* source, const char* name) {
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw InvariantError(fmt::format("shader {} ({}) does not compile: {}", name,
                                     stage == GL_VERTEX_SHADER ? "vertex" : stage == GL_GEOMETRY_SHADER ? "geometry" : "fragment", log));
  }
  return shader;
}

}  // namespace

Program::Program(const char* name, const char* vertex, const char* geometry, const char* fragment) {
  id_ = glCreateProgram();
  GLuint stages[3] = {compile(GL_VERTEX_SHADER, vertex, name), geometry ? compile(GL_GEOMETRY_SHADER, geometry, name) : 0,
                      compile(GL_FRAGMENT_SHADER, fragment, name)};
  for (GLuint s : stages)
    if (s) glAttachShader(id_, s);
  glLinkProgram(id_);
  for (GLuint s : stages)
    if (s) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(id_, sizeof log, nullptr, log);
    throw InvariantError(fmt::format("shader program {} does not link: {}", name, log));
  }
}

Program::~Program() {
  if (id_) glDeleteProgram(id_);
}
Program::Program(Program&& other) noexcept : id_(std::exchange(other.id_, 0)) {}
Program& Program::operator=(Program&& other) noexcept {
  std::swap(id_, other.id_);
  return *this;
}

Texture::Texture(int width, int height, GLenum internal_format, GLenum format, GLenum type) {
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal_format), width, height, 0, format, type, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
}
Texture::~Texture() {
  if (id) glDeleteTextures(1, &id);
}
Texture::Texture(Texture&& other) noexcept : id(std::exchange(other.id, 0)) {}
Texture& Texture::operator=(Texture&& other) noexcept {
  std::swap(id, other.id);
  return *this;
}

Framebuffer::Framebuffer(int w, int h, GLuint color, GLuint depth, const char* name) : width(w), height(h) {
  glGenFramebuffers(1, &id);
  glBindFramebuffer(GL_FRAMEBUFFER, id);
  if (color) glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
  if (depth) glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, depth, 0);
  const GLenum draw = color ? GL_COLOR_ATTACHMENT0 : GL_NONE;
  glDrawBuffers(1, &draw);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw InvariantError(fmt::format("framebuffer {} ({} x {}) is incomplete: status 0x{:x}", name, w, h, status));
}
Framebuffer::~Framebuffer() {
  if (id) glDeleteFramebuffers(1, &id);
}
Framebuffer::Framebuffer(Framebuffer&& other) noexcept
    : id(std::exchange(other.id, 0)), width(other.width), height(other.height) {}
Framebuffer& Framebuffer::operator=(Framebuffer&& other) noexcept {
  std::swap(id, other.id);
  std::swap(width, other.width);
  std::swap(height, other.height);
  return *this;
}
void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, id);
  glViewport(0, 0, width, height);
}

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw InvariantError(fmt::format("OpenGL error 0x{:x} in {}", e, where));
}

}  // namespace slosh::render
