#pragma once
// OpenGL contexts for the GPU backend.
//
// Headless (`pelt render --backend gl`, `pelt bench --backend gl`, the tests): an EGL context with
// no window, rendering into framebuffer objects only. The platforms are tried in order:
//   1. EGL_MESA_platform_surfaceless (Mesa: llvmpipe without a GPU, or any Mesa driver);
//   2. EGL_EXT_platform_device (one EGL display per GPU: NVIDIA's headless driver);
//   3. the default EGL display.
// The first that gives an OpenGL 4.3 core context (compute shaders and storage buffers, which the
// micropolygon build and the BTF tables need) is used. When none does, GlUnavailable says why:
// "no OpenGL 4.x driver found: <what each platform answered>". libEGL is opened with dlopen first,
// so a machine without it gets that message too instead of a loader abort. The CPU path never
// needs any of this.
//
// Setting the environment variable PELT_GL_DISABLE=1 makes every attempt fail as if no driver
// were installed (for testing the fallback messages).
//
// Windowed (the viewer): GLFW creates and owns the context; GlContext is not used. Everything in
// pelt/gl works on whichever context is current on the calling thread (function pointers come
// from libepoxy, which resolves them for EGL and GLX contexts alike).

#include <stdexcept>
#include <string>

namespace pelt::gl {

// No usable OpenGL 4.x driver: the message starts "no OpenGL 4.x driver found: ".
class GlUnavailable : public std::runtime_error {
 public:
  explicit GlUnavailable(const std::string& why);
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

// What the current context runs on.
struct DriverInfo {
  std::string vendor, renderer, version, platform;
  int major = 0, minor = 0;
  bool software = false;        // llvmpipe, softpipe, swrast
  std::string summary() const;  // "llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6"
};

// Information about the context current on this thread.
DriverInfo current_driver();

// A headless EGL context with OpenGL 4.3+ core, current on the thread that created it (make it
// current on another thread with make_current()). Not copyable; destroyed with the object.
class GlContext {
 public:
  // Throws GlUnavailable when no platform gives a 4.3 core context.
  GlContext();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void make_current();
  const DriverInfo& driver() const { return info_; }

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  DriverInfo info_;
};

// Whether a headless context can be created here; on false, `why` holds GlUnavailable's message.
// Creates and destroys a context (tens of milliseconds).
bool gl_available(std::string* why = nullptr);

}  // namespace pelt::gl
