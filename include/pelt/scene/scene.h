#pragma once
// The built scene, backend-neutral: made once from a SceneDesc (mesh loaded, points sampled and
// tilted, material unit and BTF loaded, lights made) and then handed, read-only, to any number
// of frame renderers (scene/frame_renderer.h: the CPU passes or the GL backend), which render
// frames of it for any camera.
//
// Every value derived from the description is computed here, in derive(): the micropolygons'
// world size (MicropolygonParams), the pattern pass's parameters, the offset surface and the
// inset body the prepass draws, the per-image tint tolerance and the camera's margin. The edits
// an interactive viewer makes go through the setters below, which change the description and
// derive again, so nothing derived from a changed value can be left behind. Each edit bumps the
// revision of what it changed; a renderer that keeps copies (the GL backend's buffers) compares
// revisions before each frame.

#include <pelt/btf/btf.h>
#include <pelt/btf/env_response.h>
#include <pelt/core/progress.h>
#include <pelt/geometry/mesh.h>
#include <pelt/material/material_unit.h>
#include <pelt/raster/camera.h>
#include <pelt/render/environment.h>
#include <pelt/render/lights.h>
#include <pelt/render/micropolygons.h>
#include <pelt/render/pattern_pass.h>
#include <pelt/render/shadow_map.h>
#include <pelt/render/surface_pass.h>
#include <pelt/sampling/surface_points.h>
#include <pelt/scene/scene_desc.h>
#include <pelt/scene/scene_objects.h>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace pelt {

class Scene {
 public:
  // Loads and prepares everything the description names; throws InputError naming the bad file.
  // With `show_progress`, each stage (the mesh, the unit, the BTF, the sampling) is reported on
  // stderr as it runs (core/progress.h: a bar on a terminal, a line per stage otherwise).
  explicit Scene(SceneDesc desc, bool show_progress = false);

  const SceneDesc& desc() const { return desc_; }
  // All objects' meshes, transformed and concatenated (scene/scene_objects.h).
  const Mesh& mesh() const { return objects_.mesh; }
  const Bounds& bounds() const { return bounds_; }
  const SurfacePoints& points() const { return points_; }
  const MaterialUnit* unit() const { return unit_ ? &*unit_ : nullptr; }
  const LowPassBtf* btf() const { return btf_ ? &*btf_ : nullptr; }
  // The directional and point lights, each with its shadow map (null when it casts none).
  const std::vector<Light>& lights() const { return lights_; }
  // Time the last set of shadow maps took to build (0 when all were reused or none is made).
  double shadow_build_ms() const { return shadow_build_ms_; }
  // Time the last set of the fur's opacity maps took to make (render/fur_shadow.h; 0 when none).
  double fur_shadow_build_ms() const { return fur_shadow_build_ms_; }
  // The environment entries of the lights, summed (null when there are none), and the BTF's
  // response to environment light (null without a BTF or without an environment).
  const Environment* environment() const { return environment_.get(); }
  const BtfEnvResponse* env_response() const { return env_response_ ? &*env_response_ : nullptr; }
  // Per mesh vertex, the light bounced off the body onto it (render/bounce.h; empty when off).
  const std::vector<Vec3>& bounce() const { return bounce_; }
  // Per mesh vertex, Δ of render/curved_horizon.h (empty without a BTF or when off).
  const std::vector<float>& horizon_lift() const { return horizon_lift_; }
  // Time the last bounce took to gather (0 when off).
  double bounce_build_ms() const { return bounce_build_ms_; }
  // Per point, what the per-image tints shade where the surface layer hides the point.
  const std::vector<ShadePoint>& point_shading() const { return point_shade_; }

  // Derived values (derive()).
  const MicropolygonParams& micropolygons() const { return micropolygons_; }
  const PatternParams& pattern() const { return pattern_; }
  const SurfaceGeometry& surface_geometry() const { return surface_geom_; }  // offset surface, if any
  const SurfaceGeometry& body_geometry() const { return body_geom_; }        // the (inset) prepass mesh
  // Whether the prepass draws other geometry than the surface pass (an inset or an offset).
  bool separate_prepass() const { return separate_prepass_; }
  // Per image: a point is "visible in the surface layer" when the layer's depth there is within
  // this distance of its own: a fraction of the micropolygon height, plus the offset, if any.
  float tint_depth_tolerance() const { return tint_depth_tolerance_; }
  // The near/far margin cameras keep around the mesh: the micropolygon size (a fraction of the
  // model's length) times the largest per-point scale, so quads standing off the surface are not
  // clipped.
  float camera_margin() const { return desc_.micropolygons.size * max_scale_; }

  // The scene's camera at the scene's resolution, or at another one; the scene's camera moved
  // to `azimuth_deg` around its target; or another camera description around this mesh.
  Camera camera() const { return camera(desc_.image.width, desc_.image.height); }
  Camera camera(int width, int height) const;
  Camera orbit(float azimuth_deg, int width, int height) const;
  Camera camera(const CameraDesc& cd, int width, int height) const;
  // The camera at `frame` of the scene's animation (scene/animation.h; the still camera when
  // there is none), at the scene's resolution or at another one.
  Camera frame_camera(int frame) const { return frame_camera(frame, desc_.image.width, desc_.image.height); }
  Camera frame_camera(int frame, int width, int height) const;
  // Points the lights that follow the camera for `cam` (a frame_camera at any resolution), from
  // the lights the scene was built with; does nothing when no light follows the camera.
  void set_lights_for_camera(const Camera& cam);

  // Edits that need no reloading (the viewer's panel, benchmarks). Each re-derives what depends
  // on the value it changes.
  void set_micropolygon_size(float size);
  void set_thresholds(const std::vector<float>& thresholds);
  void set_composite(CompositeMode mode);
  void set_lights(const std::vector<LightDesc>& lights);
  // Shadows on or off (the scene's "shadows.enabled"); the maps are kept while off.
  void set_shadows_enabled(bool enabled);
  // The fur's deep opacity maps on or off ("shadows.fur"; render/fur_shadow.h).
  void set_fur_shadows(bool enabled);
  // The bounce ("bounce.enabled") and the curved horizon ("btf.curved_horizon") on or off: the
  // same scene as one built with that value.
  void set_bounce_enabled(bool enabled);
  void set_curved_horizon(bool enabled);
  // Resamples the points (count, method, seed) and recomputes tilts and the BTF frames.
  void resample(const SamplingDesc& sampling, const TiltDesc& tilt, ProgressRange progress = {});

  // Counters bumped by the edits: points (positions, normals, tilts), geometry (the surface and
  // body meshes), lights. Parameters read every frame (micropolygons, pattern, composite,
  // tolerance) need none.
  struct Revisions {
    uint64_t points = 0, geometry = 0, lights = 0;
  };
  const Revisions& revisions() const { return revisions_; }

 private:
  void derive();
  void build_frames();
  void build_point_shading();
  void build_environment();   // from desc_.lights; reads (and keeps) the images the entries name
  void build_shadows();       // a map per shadowing light of lights_, reusing those still right
  void update_fur_shadows();  // the maps' fur lift and fur opacity (derive(), build_shadows())
  void build_bounce();        // bounce_ from the lights, shadows and environment; into the shading
  void apply_lights(
      const std::vector<LightDesc>& lights);  // set_lights without keeping them as the still lights

  SceneDesc desc_;
  SceneObjects objects_;
  float max_scale_ = 1;  // the largest of points_.scale
  Bounds bounds_;
  std::vector<Vec3> offset_dirs_;  // per vertex: the offset surface's and the inset body's push
  SurfacePoints points_;
  std::optional<MaterialUnit> unit_;
  std::optional<LowPassBtf> btf_;
  std::vector<Light> lights_;
  std::vector<std::unique_ptr<ShadowMap>> shadow_maps_;
  double shadow_build_ms_ = 0, fur_shadow_build_ms_ = 0;
  std::map<std::filesystem::path, Image> env_images_;
  std::unique_ptr<Environment> environment_;
  std::optional<BtfEnvResponse> env_response_;
  std::vector<ShadePoint> point_shade_;
  std::vector<Vec3> bounce_;
  double bounce_build_ms_ = 0;
  std::vector<float> curvature_;     // per vertex, render/curved_horizon.h's κ (the mesh's; once)
  std::vector<float> horizon_lift_;  // per vertex, Δ (derive(); empty without a BTF or when off)
  SurfaceGeometry frames_;           // the mesh with its per-vertex BTF frame axes, before offset or inset
  MicropolygonParams micropolygons_;
  PatternParams pattern_;
  SurfaceGeometry surface_geom_, body_geom_;
  bool separate_prepass_ = false;
  float tint_depth_tolerance_ = 0;
  float unit_gray_ = 0.5f;  // the unit's alpha-weighted mean gray
  Revisions revisions_;
  std::vector<LightDesc> still_lights_;  // the lights as given, for set_lights_for_camera
};

}  // namespace pelt
