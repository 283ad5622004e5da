#include <pelt/gl/objects.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace pelt::gl {

const char* gl_error_name(GLenum e) {
  switch (e) {
    case GL_NO_ERROR:
      return "GL_NO_ERROR";
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    default:
      return "unknown GL error";
  }
}

void check_gl(const char* what) {
  GLenum e = glGetError();
  if (e == GL_NO_ERROR) return;
  std::string msg = std::string(what) + ": " + gl_error_name(e);
  for (int i = 0; i < 8 && (e = glGetError()) != GL_NO_ERROR; ++i)
    msg += std::string(", ") + gl_error_name(e);
  throw GlError(msg);
}

namespace detail {
void delete_buffer(GLuint id) {
  glDeleteBuffers(1, &id);
}
void delete_texture(GLuint id) {
  glDeleteTextures(1, &id);
}
void delete_framebuffer(GLuint id) {
  glDeleteFramebuffers(1, &id);
}
void delete_vertex_array(GLuint id) {
  glDeleteVertexArrays(1, &id);
}
void delete_program(GLuint id) {
  glDeleteProgram(id);
}
void delete_shader(GLuint id) {
  glDeleteShader(id);
}
}  // namespace detail

Buffer make_buffer() {
  GLuint id = 0;
  glCreateBuffers(1, &id);
  return Buffer(id);
}
Texture make_texture(GLenum target) {
  GLuint id = 0;
  glCreateTextures(target, 1, &id);
  return Texture(id);
}
Framebuffer make_framebuffer() {
  GLuint id = 0;
  glCreateFramebuffers(1, &id);
  return Framebuffer(id);
}
VertexArray make_vertex_array() {
  GLuint id = 0;
  glCreateVertexArrays(1, &id);
  return VertexArray(id);
}

void buffer_data(const Buffer& buf, size_t bytes, const void* data) {
  // Storage of at least 16 bytes: a zero-sized buffer cannot be bound as a storage block.
  if (bytes == 0) {
    static const char zero[16] = {};
    glNamedBufferData(buf.id(), sizeof zero, zero, GL_DYNAMIC_DRAW);
    return;
  }
  glNamedBufferData(buf.id(), GLsizeiptr(bytes), data, GL_DYNAMIC_DRAW);
}

namespace {

std::string source_line(std::string_view text, int line) {
  int n = 1;
  size_t start = 0;
  while (n < line && start < text.size()) {
    const size_t nl = text.find('\n', start);
    if (nl == std::string_view::npos) return "";
    start = nl + 1, ++n;
  }
  const size_t end = text.find('\n', start);
  return std::string(
      text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
}

using ShaderHandle = Handle<detail::delete_shader>;

// The sources are concatenated into one string; `starts[i]` is the global line where piece i
// begins (1-based), so the driver's global line numbers can be mapped back.
ShaderHandle compile(GLenum stage, const std::string& program, const char* stage_name,
                     const std::vector<ShaderSource>& sources, const std::vector<std::string>& defines) {
  std::string text = "#version 430 core\n";
  for (const std::string& d : defines) text += (d.rfind("#", 0) == 0 ? d : "#define " + d) + "\n";
  std::vector<ShaderSource> pieces{{"<header>", ""}};
  std::vector<int> starts{1};
  int line = 1 + int(1 + defines.size());
  for (const ShaderSource& src : sources) {
    pieces.push_back(src);
    starts.push_back(line);
    std::string body(src.text);
    if (body.empty() || body.back() != '\n') body += '\n';
    line += int(std::count(body.begin(), body.end(), '\n'));
    text += body;
  }
  const char* ptr = text.c_str();
  ShaderHandle sh(glCreateShader(stage));
  glShaderSource(sh.id(), 1, &ptr, nullptr);
  glCompileShader(sh.id());
  GLint ok = 0;
  glGetShaderiv(sh.id(), GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(sh.id(), GL_INFO_LOG_LENGTH, &len);
    std::string log(size_t(std::max(len, 1)), '\0');
    glGetShaderInfoLog(sh.id(), GLsizei(log.size()), nullptr, log.data());
    log.resize(std::strlen(log.c_str()));
    throw GlError("GL shader program '" + program + "', " + stage_name + " stage, does not compile:\n" +
                  explain_shader_log(log, sources, starts));
  }
  return sh;
}

GLuint link(const std::string& name, const std::vector<GLuint>& shaders) {
  const GLuint id = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(id, s);
  glLinkProgram(id);
  for (GLuint s : shaders) glDetachShader(id, s);
  GLint ok = 0;
  glGetProgramiv(id, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(id, GL_INFO_LOG_LENGTH, &len);
    std::string log(size_t(std::max(len, 1)), '\0');
    glGetProgramInfoLog(id, GLsizei(log.size()), nullptr, log.data());
    log.resize(std::strlen(log.c_str()));
    glDeleteProgram(id);
    throw GlError("GL shader program '" + name + "' does not link:\n" + log);
  }
  return id;
}

}  // namespace

std::string explain_shader_log(const std::string& log, const std::vector<ShaderSource>& sources,
                               const std::vector<int>& starts) {
  std::istringstream in(log);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    // Mesa: "1:12(5): error: ..."; NVIDIA: "1(12) : error C0000: ...".
    size_t i = 0;
    while (i < line.size() && std::isdigit(static_cast<unsigned char>(line[i]))) ++i;
    int file = -1, lno = -1;
    size_t rest = 0;
    if (i > 0 && i < line.size() && (line[i] == ':' || line[i] == '(')) {
      const bool mesa = line[i] == ':';
      file = std::atoi(line.substr(0, i).c_str());
      size_t j = i + 1;
      while (j < line.size() && std::isdigit(static_cast<unsigned char>(line[j]))) ++j;
      if (j > i + 1) {
        lno = std::atoi(line.substr(i + 1, j - i - 1).c_str());
        if (mesa) {
          if (j < line.size() && line[j] == '(')
            j = line.find(')', j) == std::string::npos ? j : line.find(')', j) + 1;
        } else if (j < line.size() && line[j] == ')') {
          ++j;
        }
        while (j < line.size() && (line[j] == ':' || line[j] == ' ')) ++j;
        rest = j;
      }
    }
    // Map the global line to the piece holding it (starts[0] is the header).
    int piece = -1;
    if (file >= 0 && lno >= 1) {
      for (size_t k = 1; k < starts.size(); ++k)
        if (lno >= starts[k]) piece = int(k) - 1;
      if (piece >= 0) lno -= starts[size_t(piece) + 1] - 1;
    }
    if (piece >= 0 && size_t(piece) < sources.size()) {
      const ShaderSource& s = sources[size_t(piece)];
      out += "  " + s.name + ":" + std::to_string(lno) + ": " + line.substr(rest) + "\n";
      const std::string src = source_line(s.text, lno);
      if (!src.empty()) out += "      " + std::to_string(lno) + " | " + src + "\n";
    } else {
      out += "  " + line + "\n";
    }
  }
  return out;
}

Program Program::graphics(const std::string& name, const std::vector<ShaderSource>& vertex,
                          const std::vector<ShaderSource>& fragment,
                          const std::vector<std::string>& defines) {
  const ShaderHandle vs = compile(GL_VERTEX_SHADER, name, "vertex", vertex, defines);
  const ShaderHandle fs = compile(GL_FRAGMENT_SHADER, name, "fragment", fragment, defines);
  Program p;
  p.handle_ = Handle<detail::delete_program>(link(name, {vs.id(), fs.id()}));
  p.name_ = name;
  return p;
}

Program Program::compute(const std::string& name, const std::vector<ShaderSource>& source,
                         const std::vector<std::string>& defines) {
  const ShaderHandle cs = compile(GL_COMPUTE_SHADER, name, "compute", source, defines);
  Program p;
  p.handle_ = Handle<detail::delete_program>(link(name, {cs.id()}));
  p.name_ = name;
  return p;
}

void check_framebuffer(const char* what) {
  const GLenum s = glCheckFramebufferStatus(GL_DRAW_FRAMEBUFFER);
  if (s == GL_FRAMEBUFFER_COMPLETE) return;
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%x", unsigned(s));
  throw GlError(std::string(what) + ": framebuffer incomplete (status " + buf + ")");
}

}  // namespace pelt::gl
