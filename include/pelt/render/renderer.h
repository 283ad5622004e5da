#pragma once
// The whole frame (docs/design.md, "Data flow"): a Renderer is built once from a SceneDesc — mesh
// loaded, points sampled and tilted, material unit and BTF loaded — then renders any number of
// frames for any camera, reusing its buffers:
//
//   surface pass (BTF shading of the mesh, or of its offset surface) → depth prepass
//   → micropolygons built for the camera → pattern pass (K thresholds, order-free)
//   → composite (per pixel, or per image with per-micropolygon tints).
//
// A scene with a unit and no BTF renders the pattern alone (white surface); one with a BTF and
// no unit renders the surface alone; one with neither renders the mesh with Lambert shading.

#include <pelt/btf/btf.h>
#include <pelt/core/image.h>
#include <pelt/geometry/mesh.h>
#include <pelt/io/scene.h>
#include <pelt/material/material_unit.h>
#include <pelt/raster/camera.h>
#include <pelt/render/lights.h>
#include <pelt/render/micropolygons.h>
#include <pelt/render/pattern_pass.h>
#include <pelt/render/surface_pass.h>
#include <pelt/sampling/surface_points.h>

#include <memory>
#include <optional>

namespace pelt {

// Milliseconds per stage, each its own span: stages that run concurrently (see Renderer::render)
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
  size_t micropolygons = 0;
  size_t tints_computed_at_point = 0;  // per image: points hidden in the surface layer
  FrameTimings timings;
};

class Renderer {
 public:
  // Loads and prepares everything the scene names; throws InputError naming the bad file. With
  // `show_progress`, each stage (the mesh, the unit, the BTF, the sampling) is reported on
  // stderr as it runs (core/progress.h: a bar on a terminal, a line per stage otherwise).
  explicit Renderer(SceneDesc desc, bool show_progress = false);
  ~Renderer();

  const SceneDesc& desc() const { return desc_; }
  const Mesh& mesh() const { return mesh_; }
  const SurfacePoints& points() const { return points_; }
  bool has_unit() const { return unit_.has_value(); }
  bool has_btf() const { return btf_.has_value(); }
  const MaterialUnit* unit() const { return unit_ ? &*unit_ : nullptr; }
  float micropolygon_height() const { return params_.height; }

  // The scene's camera at the scene's resolution, or at another one.
  Camera camera() const { return camera(desc_.image.width, desc_.image.height); }
  Camera camera(int width, int height) const;
  // The scene's camera moved to `azimuth_deg` around its target.
  Camera orbit(float azimuth_deg, int width, int height) const;

  Frame render(const Camera& cam);
  // The same into `frame`, reusing its buffers (what an interactive loop or a benchmark does:
  // no per-frame allocation of the frame's images).
  void render(const Camera& cam, Frame& frame);

  // What the passes read, for the GL backend (gl/gl_renderer.h).
  const LowPassBtf* btf() const { return btf_ ? &*btf_ : nullptr; }
  const std::vector<Light>& lights() const { return lights_; }
  const SurfaceGeometry& surface_geometry() const { return surface_geom_; }  // offset surface, if any
  const SurfaceGeometry& body_geometry() const { return body_geom_; }        // the (inset) prepass mesh
  const PatternSettings& pattern_settings() const { return pattern_; }
  const MicropolygonParams& micropolygon_params() const { return params_; }
  // Per image: a point is "visible in the surface layer" when the layer's depth there is within
  // this distance of its own: a fraction of the micropolygon height, plus the offset, if any.
  float tint_depth_tolerance() const { return 0.25f * params_.height + desc_.btf.offset * bounds_.length(); }

  // Changes that do not need reloading (used by the viewer and benchmarks).
  PatternSettings& pattern_settings() { return pattern_; }
  MicropolygonParams& micropolygon_params() { return params_; }
  void set_composite(CompositeMode m) { desc_.composite = m; }
  void set_lights(const std::vector<LightDesc>& lights);
  // Resamples the points (count, method, seed) and recomputes tilts (tilt desc).
  void resample(const SamplingDesc& sampling, const TiltDesc& tilt, ProgressRange progress = {});

 private:
  void build_geometry();
  void build_point_shading();

  SceneDesc desc_;
  Mesh mesh_;
  Bounds bounds_;
  SurfacePoints points_;
  std::optional<MaterialUnit> unit_;
  std::optional<LowPassBtf> btf_;
  std::vector<Light> lights_;
  std::unique_ptr<SurfaceShader> shader_;
  std::unique_ptr<ViewSelector> selector_;
  MicropolygonParams params_;
  PatternSettings pattern_;
  SurfaceGeometry surface_geom_;         // offset surface for the surface pass
  SurfaceGeometry body_geom_;            // the mesh pushed inward by the prepass inset, for the depth prepass
  bool separate_prepass_ = false;        // the prepass geometry differs from the surface pass's
  std::vector<ShadePoint> point_shade_;  // per point, for per-image tints
  // Per-frame buffers.
  std::vector<Micropolygon> mps_;
  PatternScratch pattern_scratch_;
  MeshRasterScratch mesh_scratch_;
  MeshRasterScratch prepass_scratch_;  // its own: the prepass runs alongside the surface pass
  DepthImage prepass_;
  DepthImage surface_depth_;
  // The unit's alpha supports per view and level for the smallest threshold (pattern pass crop).
  std::vector<std::vector<UnitTexture::UvBox>> supports_;
  float support_cutoff_ = -1.0f;
};

}  // namespace pelt
