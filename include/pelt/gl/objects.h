#pragma once
// Owning handles for OpenGL objects and the shader compile/link helpers of the GPU backend.
// Every handle deletes its object when it dies; they need the context that created them to be
// current then. Errors from the driver (a shader that does not compile, a framebuffer that is
// incomplete, a GL error after a call) throw GlError with a message naming what failed.

#include <epoxy/gl.h>

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pelt::gl {

// A failure inside the GL backend (shader compilation, an incomplete framebuffer, a GL error).
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "GL_INVALID_OPERATION" etc.
const char* gl_error_name(GLenum e);
// Throws GlError("<what>: GL_...") when glGetError reports an error (and drains the queue).
void check_gl(const char* what);

// A move-only GL name with its delete function.
template <void (*Delete)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) reset(), id_ = std::exchange(o.id_, 0);
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  GLuint id() const { return id_; }
  explicit operator bool() const { return id_ != 0; }
  void reset() {
    if (id_) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

namespace detail {
void delete_buffer(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_program(GLuint id);
void delete_shader(GLuint id);
}  // namespace detail

using Buffer = Handle<detail::delete_buffer>;
using Texture = Handle<detail::delete_texture>;
using Framebuffer = Handle<detail::delete_framebuffer>;
using VertexArray = Handle<detail::delete_vertex_array>;

Buffer make_buffer();
Texture make_texture(GLenum target);
Framebuffer make_framebuffer();
VertexArray make_vertex_array();

// Uploads `bytes` bytes into `buf` (replacing its storage; GL_DYNAMIC_DRAW).
void buffer_data(const Buffer& buf, size_t bytes, const void* data);
template <class T>
void buffer_data(const Buffer& buf, const std::vector<T>& v) {
  buffer_data(buf, v.size() * sizeof(T), v.empty() ? nullptr : v.data());
}

// One piece of GLSL source with a name for error messages ("btf.glsl").
struct ShaderSource {
  std::string name;
  std::string_view text;
};

// A linked program. The sources of each stage are concatenated after a "#version 430 core"
// line (plus `defines`, one "#define ..." per entry), and the driver's line numbers are mapped
// back to the piece and its own line: a compile error reads
//   GL shader program 'pattern', fragment stage, does not compile:
//   pattern.frag:12: error: `foo' undeclared
//       12 |   foo = 1.0;
class Program {
 public:
  Program() = default;
  static Program graphics(const std::string& name, const std::vector<ShaderSource>& vertex,
                          const std::vector<ShaderSource>& fragment,
                          const std::vector<std::string>& defines = {});
  static Program compute(const std::string& name, const std::vector<ShaderSource>& source,
                         const std::vector<std::string>& defines = {});

  GLuint id() const { return handle_.id(); }
  explicit operator bool() const { return bool(handle_); }
  void use() const { glUseProgram(handle_.id()); }
  // Location of a uniform (-1 when the compiler removed it; setting -1 is a no-op in GL).
  GLint uniform(const char* name) const { return glGetUniformLocation(handle_.id(), name); }
  const std::string& name() const { return name_; }

 private:
  Handle<detail::delete_program> handle_;
  std::string name_;
};

// Formats a driver's compile log against the sources (exposed for tests): every "0:LINE(...)"
// (Mesa) or "0(LINE)" (NVIDIA) location, LINE counted in the concatenated text where piece i
// starts at line starts[i + 1] (starts[0]: the header), becomes "name:LINE" and the source line.
std::string explain_shader_log(const std::string& log, const std::vector<ShaderSource>& sources,
                               const std::vector<int>& starts);

// Throws GlError naming `what` when the bound draw framebuffer is incomplete.
void check_framebuffer(const char* what);

}  // namespace pelt::gl
