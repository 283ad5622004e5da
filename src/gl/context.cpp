#include <pelt/gl/context.h>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace pelt::gl {

namespace {

constexpr int kMajor = 4, kMinor = 3;  // compute shaders and storage buffers

std::string egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS:
      return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE:
      return "EGL_BAD_SURFACE";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%x", unsigned(e));
      return buf;
    }
  }
}

bool has_word(const char* list, const char* word) {
  if (!list) return false;
  const size_t n = std::strlen(word);
  for (const char* p = list; (p = std::strstr(p, word)) != nullptr; p += n) {
    const bool start = p == list || p[-1] == ' ';
    const bool end = p[n] == '\0' || p[n] == ' ';
    if (start && end) return true;
  }
  return false;
}

bool disabled_by_env() {
  const char* v = std::getenv("PELT_GL_DISABLE");
  return v && *v && std::strcmp(v, "0") != 0;
}

// Tries to create a 4.3 core context on `display`. On success fills ctx and returns "".
std::string try_display(EGLDisplay display, EGLContext& ctx) {
  if (display == EGL_NO_DISPLAY) return "no display (" + egl_error_name(eglGetError()) + ")";
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor))
    return "eglInitialize failed (" + egl_error_name(eglGetError()) + ")";
  if (!eglBindAPI(EGL_OPENGL_API)) return "no desktop OpenGL API (" + egl_error_name(eglGetError()) + ")";
  const char* ext = eglQueryString(display, EGL_EXTENSIONS);
  EGLConfig config = nullptr;
  if (!has_word(ext, "EGL_KHR_no_config_context") && !has_word(ext, "EGL_MESA_configless_context")) {
    const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                              EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(display, attribs, &config, 1, &n) || n < 1) return "no OpenGL-capable EGL config";
  }
  if (!has_word(ext, "EGL_KHR_surfaceless_context")) return "no EGL_KHR_surfaceless_context";
  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                kMajor,
                                EGL_CONTEXT_MINOR_VERSION,
                                kMinor,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                EGL_NONE};
  ctx = eglCreateContext(display, config, EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) {
    return "the driver refused an OpenGL " + std::to_string(kMajor) + "." + std::to_string(kMinor) +
           " core context (" + egl_error_name(eglGetError()) + ")";
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    const std::string e = egl_error_name(eglGetError());
    eglDestroyContext(display, ctx);
    ctx = EGL_NO_CONTEXT;
    return "eglMakeCurrent failed (" + e + ")";
  }
  if (epoxy_gl_version() < kMajor * 10 + kMinor) {
    const int v = epoxy_gl_version();
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, ctx);
    ctx = EGL_NO_CONTEXT;
    return "OpenGL " + std::to_string(v / 10) + "." + std::to_string(v % 10) + " only";
  }
  return "";
}

}  // namespace

GlUnavailable::GlUnavailable(const std::string& why)
    : std::runtime_error("no OpenGL 4.x driver found: " + why), reason_(why) {}

std::string DriverInfo::summary() const {
  std::string s = renderer + ", OpenGL " + version;
  if (!platform.empty()) s += " (EGL " + platform + ")";
  return s;
}

DriverInfo current_driver() {
  DriverInfo d;
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
  };
  d.vendor = str(GL_VENDOR);
  d.renderer = str(GL_RENDERER);
  d.version = str(GL_VERSION);
  glGetIntegerv(GL_MAJOR_VERSION, &d.major);
  glGetIntegerv(GL_MINOR_VERSION, &d.minor);
  d.software = d.renderer.find("llvmpipe") != std::string::npos ||
               d.renderer.find("softpipe") != std::string::npos ||
               d.renderer.find("swrast") != std::string::npos;
  return d;
}

GlContext::GlContext() {
  if (disabled_by_env()) throw GlUnavailable("disabled by PELT_GL_DISABLE");
  // libepoxy aborts the process when libEGL is missing; look for it first.
  void* lib = dlopen("libEGL.so.1", RTLD_LAZY | RTLD_LOCAL);
  if (!lib) {
    const char* e = dlerror();
    throw GlUnavailable(std::string("libEGL.so.1 cannot be loaded (") + (e ? e : "?") +
                        "); install libegl1 and a driver (Mesa: libegl-mesa0 libgl1-mesa-dri)");
  }
  dlclose(lib);

  std::vector<std::string> tried;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const bool platform_base = has_word(client, "EGL_EXT_platform_base");
  EGLContext ctx = EGL_NO_CONTEXT;
  auto attempt = [&](EGLDisplay d, const std::string& name) {
    const std::string why = try_display(d, ctx);
    if (why.empty()) {
      display_ = d, context_ = ctx, info_.platform = name;
      return true;
    }
    tried.push_back(name + ": " + why);
    return false;
  };
  bool ok = false;
  if (platform_base && has_word(client, "EGL_MESA_platform_surfaceless")) {
    ok = attempt(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                 "surfaceless");
  }
  if (!ok && platform_base && has_word(client, "EGL_EXT_platform_device") &&
      has_word(client, "EGL_EXT_device_enumeration")) {
    EGLDeviceEXT devices[16];
    EGLint n = 0;
    if (eglQueryDevicesEXT(16, devices, &n)) {
      for (EGLint i = 0; i < n && !ok; ++i) {
        ok = attempt(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr),
                     "device " + std::to_string(i));
      }
    }
  }
  if (!ok) ok = attempt(eglGetDisplay(EGL_DEFAULT_DISPLAY), "default display");
  if (!ok) {
    std::string why;
    for (const std::string& t : tried) why += (why.empty() ? "" : "; ") + t;
    throw GlUnavailable(why);
  }
  const std::string platform = info_.platform;
  info_ = current_driver();
  info_.platform = platform;
}

GlContext::~GlContext() {
  if (!context_) return;
  const EGLDisplay d = static_cast<EGLDisplay>(display_);
  if (eglGetCurrentContext() == static_cast<EGLContext>(context_))
    eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(d, static_cast<EGLContext>(context_));
  // The display stays initialised: Mesa shares it between all users in the process.
}

void GlContext::make_current() {
  eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                 static_cast<EGLContext>(context_));
}

bool gl_available(std::string* why) {
  try {
    GlContext c;
    return true;
  } catch (const GlUnavailable& e) {
    if (why) *why = e.what();
    return false;
  }
}

}  // namespace pelt::gl
