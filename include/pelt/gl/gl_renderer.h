#pragma once
// The GPU backend: the passes of the CPU renderer (scene/cpu_renderer.h) as OpenGL 4.3 shaders (paper
// §4.2–4.5).
//
//   surface pass      the (offset) mesh rasterised with a depth buffer and shaded per pixel by
//                     the low-pass BTF (or Lambert, or white), the same lookup as BtfShader;
//   micropolygons     a compute shader builds one micropolygon per surface point from its
//                     attributes (position, normal, tilt, index): culling, both creation rules
//                     with their blend band, the material unit's view selection, the mip level
//                     and, per image, the tint read from the surface layer at the point's
//                     projection (or computed at the point where it is hidden there);
//   pattern pass      6 vertices per instance expand each micropolygon; the unit's views are a
//                     texture array with their mip pyramids; the alpha test is a `discard`; the
//                     K thresholds go to K layers of a layered framebuffer, each with its own
//                     depth buffer holding the depth prepass (the body mesh), then averaged;
//   composite         per pixel (with the CPU's dilation of the surface under the fur's
//                     silhouette) or per image, over the scene's background.
//
// The K thresholds are drawn either by one instanced draw call that routes instance k·N + i to
// layer k (PatternParams::single_traversal, the default; needs gl_Layer in the vertex shader,
// GL_ARB_shader_viewport_layer_array), or by K calls, one per layer (the reference); both give
// the same image.
//
// Differences from the CPU path (docs/gl.md): the GPU's rasteriser (its own sub-pixel snapping
// and interpolation) decides edge pixels; exact depth ties between micropolygons go to the one
// drawn first, i.e. the lower point index, as on the CPU — but GPU and CPU depths differ in the
// last bits, so which of two coincident fragments wins can differ; ties between a micropolygon
// and the body (the prepass) go to the body on the GPU and to the micropolygon on the CPU.
//
// A GlRenderer uses the GL context current on the calling thread (a GlContext, or the viewer's
// window) and must be used and destroyed with that context current.

#include <pelt/btf/btf.h>
#include <pelt/btf/env_response.h>
#include <pelt/core/image.h>
#include <pelt/gl/context.h>
#include <pelt/gl/objects.h>
#include <pelt/material/material_unit.h>
#include <pelt/raster/camera.h>
#include <pelt/render/environment.h>
#include <pelt/render/lights.h>
#include <pelt/render/micropolygons.h>
#include <pelt/render/pattern_pass.h>
#include <pelt/render/surface_pass.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>

#include <memory>
#include <vector>

namespace pelt::gl {

// Everything the GPU passes read: the GPU-side copy of a Scene (gl_scene()), or built by hand in
// tests. The
// unit and the BTF are borrowed and must outlive the GlRenderer.
struct GlScene {
  SurfaceGeometry surface;  // shaded by the surface pass (possibly the offset surface)
  SurfaceGeometry body;     // the mesh itself, for the depth prepass
  // The sampled points (sampling/surface_points.h); uvs empty when the mesh has none.
  std::vector<Vec3> positions, normals, tilts;
  std::vector<Vec2> uvs;
  // Per point, optional (empty: 1 / white): the size scale and the tint (SurfacePoints).
  std::vector<float> scales;
  std::vector<Vec3> tints;
  // Per point, the bounce (rgb) and the horizon lift (w) of Scene::point_shading (empty: none).
  std::vector<Vec4> bounce;
  const MaterialUnit* unit = nullptr;  // null: no pattern pass
  UnitSelect select = UnitSelect::Nearest;
  const LowPassBtf* btf = nullptr;  // null: white (with a unit) or Lambert shading
  float uv_scale = 1.0f, exposure = 1.0f;
  std::vector<Light> lights;
  // The environment light (null: none) and, with a BTF, the BTF's response to it (both borrowed).
  const Environment* environment = nullptr;
  const BtfEnvResponse* env_response = nullptr;
  MicropolygonParams micropolygons;
  PatternParams pattern;
  bool depth_prepass = true;
  CompositeMode composite = CompositeMode::PerPixel;
  float local_mean = 0.0f;  // pattern.local_mean: the per-pixel composite's local mean (LocalMean)
  Vec4 background{1, 1, 1, 1};
  float tint_depth_tolerance = 0;  // per image: "visible in the surface layer" (world units)
  Bounds bounds;                   // the mesh's: the per-pixel fill radius (fill_radius_for)
};

// The GlScene of a Scene's current state (its points, geometry, parameters, unit and BTF).
GlScene gl_scene(const Scene& scene);
// Per point, the bounce and horizon lift of Scene::point_shading (empty when the scene has neither).
std::vector<Vec4> point_bounce(const Scene& scene);

class GlRenderer {
 public:
  // Uploads the scene and compiles the programs. Throws GlError when the driver refuses a
  // program or a resource, InputError when the unit cannot be a texture array (views of
  // different sizes).
  explicit GlRenderer(GlScene scene);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Renders a frame and reads back its layers (same layouts as CpuRenderer::render: surface RGBA,
  // pattern gray + coverage or RGB + coverage, final RGBA). Timings are wall-clock per pass,
  // each pass finished (glFinish) before the next starts.
  Frame render(const Camera& cam);
  // Renders without reading back: the final image stays in final_texture() (RGBA32F, rows
  // bottom-up as GL stores them). `timings` (optional) as in render(); `finish` = false lets the
  // passes overlap (the viewer), and then only total_ms is meaningful.
  void draw(const Camera& cam, FrameTimings* timings = nullptr, bool finish = true);
  GLuint final_texture() const;
  // Draws the last final image into the current framebuffer's viewport, sRGB-encoded, over
  // `backdrop` where it is transparent.
  void present(int width, int height, const Vec3& backdrop = Vec3(0.5f));
  // Micropolygons kept (not culled) in the last frame, and per-image tints computed at the point.
  size_t last_micropolygons() const { return last_kept_; }
  size_t last_tints_at_point() const { return last_tints_at_point_; }

  // Settings read every frame: micropolygon parameters, thresholds, composite mode, background,
  // lights, the environment. Changing points or geometry needs the calls below.
  GlScene& scene() { return scene_; }
  const GlScene& scene() const { return scene_; }
  void points_changed();    // after editing positions / normals / tilts / uvs
  void geometry_changed();  // after editing surface / body

  bool layered() const { return layered_; }  // whether single_traversal can use one draw call

  // The micropolygons the GPU built for the last frame, read back in point order with the culled
  // ones left out (as build_micropolygons returns them; `second_rule` set where the first rule's
  // weight is below 1), and their per-image tints (empty unless the composite is per image).
  // For tests and tools: it stalls the pipeline.
  std::vector<Micropolygon> read_micropolygons(std::vector<Vec3>* tints = nullptr) const;

 private:
  struct Impl;
  GlScene scene_;
  std::unique_ptr<Impl> impl_;
  bool layered_ = false;
  size_t last_kept_ = 0, last_tints_at_point_ = 0;
};

}  // namespace pelt::gl
