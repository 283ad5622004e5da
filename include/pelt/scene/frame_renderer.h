#pragma once
// Frame renderers: the backends that draw frames of a built Scene (scene/scene.h). One
// interface, two implementations, chosen by name in one place (make_frame_renderer):
//
//   cpu   the passes of render/ on the CPU's cores (scene/cpu_renderer.h);
//   gl    the same passes as OpenGL 4.3 shaders, headless through EGL or in the viewer's window
//         (gl/gl_frame_renderer.h); present only where pelt was built with the GL backend.
//
// A renderer borrows the scene, which must outlive it; it reads the scene's parameters every
// frame and, where it keeps copies (the GL backend's buffers), refreshes them when the scene's
// revisions change, so an edit made through the Scene's setters shows in the next frame.

#include <pelt/core/image.h>
#include <pelt/core/names.h>
#include <pelt/raster/camera.h>

#include <memory>
#include <string>

namespace pelt {

class Scene;

// Milliseconds per stage, each its own span: stages that run concurrently (see CpuRenderer)
// overlap, so they can add up to more than total_ms, the frame's wall time.
struct FrameTimings {
  double build_ms = 0;      // micropolygon creation
  double surface_ms = 0;    // from the frame's start until the BTF (surface) pass and depth prepass are done
  double pattern_ms = 0;    // pattern pass
  double composite_ms = 0;  // per-image tints and compositing
  double total_ms = 0;
};

struct Frame {
  Image surface;  // RGBA: the BTF layer (or Lambert / white)
  Image pattern;  // gray + coverage (per pixel) or RGB + coverage (per image); empty without a unit
  Image final;    // RGBA over the scene's background
  // Asked for by the caller before render() (production outputs, `pelt render -o x.exr`): the
  // surface layer's depth, 1 channel, the distance from the eye along the view direction
  // (+inf where no surface is seen). Left empty otherwise, at no cost; the CPU backend fills it.
  bool want_depth = false;
  Image depth;
  // Also asked for (the CPU backend fills them; GL leaves them empty): the surface layer's
  // shading normal (3 channels, world space, 0 where no surface is seen), and the point whose
  // micropolygon is drawn at each pixel at the middle threshold 0.5 (1 channel, the point's
  // index in the scene's points as a float, -1 where none is: background, the body between
  // strands, or a texel of gray 0). Each costs one more pass, made only when asked for.
  bool want_normal = false, want_point_id = false;
  Image normal, point_id;
  size_t micropolygons = 0;
  size_t tints_computed_at_point = 0;  // per image: points hidden in the surface layer
  FrameTimings timings;
};

enum class Backend { Cpu, Gl };
inline constexpr auto kBackendNames = name_table<Backend>({{Backend::Cpu, "cpu"}, {Backend::Gl, "gl"}});

class FrameRenderer {
 public:
  virtual ~FrameRenderer() = default;
  // Renders a frame of the scene into `frame`, reusing its buffers (an interactive loop or a
  // benchmark allocates no images per frame).
  virtual void render(const Camera& cam, Frame& frame) = 0;
  Frame render(const Camera& cam) {
    Frame f;
    render(cam, f);
    return f;
  }
  // What runs the passes, for reports: "cpu", or the GL driver's renderer string.
  virtual std::string device() const = 0;
};

// The backend `backend` for `scene`. Throws std::runtime_error when this pelt was built without
// it; the GL backend throws GlUnavailable where no OpenGL 4.3 driver can be opened.
std::unique_ptr<FrameRenderer> make_frame_renderer(Backend backend, const Scene& scene);

// A backend built in a module above this one (the GL backend) registers its factory here when
// its library is linked (see src/gl/CMakeLists.txt).
using FrameRendererFactory = std::unique_ptr<FrameRenderer> (*)(const Scene& scene);
struct BackendRegistration {
  BackendRegistration(Backend backend, FrameRendererFactory factory);
};

}  // namespace pelt
