#pragma once
// Small owners for GL objects (programs, textures, framebuffers, buffers) and shader compilation.
#include "render/gl.hpp"

#include <Eigen/Core>

namespace slosh::render {

// A linked program; a shader that does not compile is a bug here, so it throws InvariantError
// with the driver's log and the shader's name.
class Program {
 public:
  Program() = default;
  Program(const char* name, const char* vertex, const char* geometry, const char* fragment);
  ~Program();
  Program(Program&& other) noexcept;
  Program& operator=(Program&& other) noexcept;
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  void use() const { glUseProgram(id_); }
  GLint location(const char* uniform) const { return glGetUniformLocation(id_, uniform); }
  void set(const char* uniform, int v) const { glUniform1i(location(uniform), v); }
  void set(const char* uniform, float v) const { glUniform1f(location(uniform), v); }
  void set(const char* uniform, float x, float y) const { glUniform2f(location(uniform), x, y); }
  void set(const char* uniform, const Eigen::Vector3f& v) const { glUniform3f(location(uniform), v.x(), v.y(), v.z()); }
  void set(const char* uniform, const Eigen::Matrix4f& m) const { glUniformMatrix4fv(location(uniform), 1, GL_FALSE, m.data()); }
  void set(const char* uniform, const Eigen::Matrix3f& m) const { glUniformMatrix3fv(location(uniform), 1, GL_FALSE, m.data()); }

 private:
  GLuint id_ = 0;
};

// A 2D texture of one internal format, nearest filtering, clamped.
struct Texture {
  GLuint id = 0;
  Texture() = default;
  Texture(int width, int height, GLenum internal_format, GLenum format, GLenum type);
  ~Texture();
  Texture(Texture&& other) noexcept;
  Texture& operator=(Texture&& other) noexcept;
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;
};

// A framebuffer with up to one colour texture and one depth texture.
struct Framebuffer {
  GLuint id = 0;
  int width = 0, height = 0;
  Framebuffer() = default;
  Framebuffer(int width, int height, GLuint color, GLuint depth, const char* name);
  ~Framebuffer();
  Framebuffer(Framebuffer&& other) noexcept;
  Framebuffer& operator=(Framebuffer&& other) noexcept;
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;
  void bind() const;  // and sets the viewport
};

// Throws InvariantError naming where when glGetError reports an error.
void check_gl(const char* where);

}  // namespace slosh::render
