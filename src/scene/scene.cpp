#include <pelt/scene/scene.h>

#include <pelt/btf/pbtf.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>
#include <pelt/io/image_io.h>
#include <pelt/material/unit_storage.h>
#include <pelt/render/bounce.h>
#include <pelt/render/fur_shadow.h>
#include <pelt/render/unit_selector.h>
#include <pelt/sampling/tilt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace pelt {
namespace {

// Alpha-weighted mean gray of a unit's images: the colour of the fur "between strands".
float mean_unit_gray(const MaterialUnit& unit) {
  GraySums sums;
  for (const UnitView& view : unit.views) sums.add(view.image);
  return float(sums.mean(0.5));
}

}  // namespace

Scene::Scene(SceneDesc desc, bool show_progress) : desc_(std::move(desc)) {
  // A stage of the loading, reported when asked for.
  auto stage = [&](const std::string& label, auto&& work) {
    std::optional<Progress> p;
    if (show_progress) p.emplace(label, 0, Progress::Lines::End);
    work();
  };
  stage("loading the mesh " + desc_.mesh.path.filename().string() +
            (desc_.objects.size() > 1 ? " and " + std::to_string(desc_.objects.size() - 1) + " more" : ""),
        [&] { objects_ = load_objects(desc_); });
  bounds_ = objects_.mesh.bounds();
  offset_dirs_ = offset_directions(objects_.mesh);
  check_tilt_desc(objects_.mesh, desc_.tilt, desc_.mesh.path.string());
  if (!desc_.unit.path.empty()) {
    stage("loading the unit " + desc_.unit.path.filename().string(),
          [&] { unit_ = load_unit(desc_.unit.path); });
    const UnitNormalize nz = desc_.unit.normalize;
    if (nz == UnitNormalize::View || (nz == UnitNormalize::Auto && !desc_.btf.path.empty()))
      normalize_view_gray(*unit_);
    unit_gray_ = mean_unit_gray(*unit_);
  }
  if (!desc_.btf.path.empty())
    stage("loading the BTF " + desc_.btf.path.filename().string(), [&] {
      btf_ = read_pbtf(desc_.btf.path);
      btf_->set_light_below_horizon_deg(desc_.btf.below_horizon_deg);
    });
  lights_ = make_lights(desc_.lights);
  still_lights_ = desc_.lights;
  build_shadows();
  build_environment();
  build_bounce();
  if (unit_) {
    std::optional<Progress> p;
    if (show_progress)
      p.emplace("sampling " + std::to_string(desc_.sampling.count) + " points", 1000, Progress::Lines::End);
    resample(desc_.sampling, desc_.tilt, p ? ProgressRange{&*p} : ProgressRange{});
  }
  build_frames();
  derive();
}

void Scene::derive() {
  const MicropolygonDesc& md = desc_.micropolygons;
  MicropolygonParams& p = micropolygons_;
  p.height = md.size * bounds_.length();
  float aspect = md.aspect;
  if (unit_ && aspect <= 0) aspect = unit_->views.front().aspect;
  if (aspect <= 0) aspect = 0.5f;
  p.width = aspect * p.height;
  p.switch_rad = radians(md.switch_deg);
  p.blend_rad = radians(md.blend_deg);
  p.anchor = md.anchor;
  p.cull_backfacing = md.cull_backfacing;
  p.cull_min_cos = -std::sin(radians(md.cull_margin_deg));
  if (unit_) {
    p.view_root_v.clear();
    for (const UnitView& v : unit_->views) p.view_root_v.push_back(v.root.y);
    p.image_width = unit_->views.front().image.width();
    p.image_height = unit_->views.front().image.height();
    p.strand_texels = desc_.pattern.mip_level == MipLevel::Strand ? unit_->texture.strand_width() : 0.0f;
    p.max_sharpen = desc_.pattern.mip_sharpen;
  }

  pattern_.thresholds = desc_.pattern.thresholds;
  pattern_.single_traversal = desc_.pattern.single_traversal;
  pattern_.threshold_jitter = desc_.pattern.threshold_jitter;
  pattern_.base_gray = desc_.pattern.body_gray;
  if (unit_ && std::isnan(pattern_.base_gray)) pattern_.base_gray = 0.5f * unit_gray_;

  const float offset = desc_.btf.offset * bounds_.length();
  const float inset = md.prepass_inset * p.height;
  separate_prepass_ = offset != 0 || inset != 0;
  surface_geom_ = frames_;
  body_geom_ = frames_;
  // Vertices at one position (a uv seam, a crease) move alike, so neither surface tears open.
  for (size_t i = 0; i < objects_.mesh.positions.size(); ++i) {
    surface_geom_.positions[i] += offset * offset_dirs_[i];
    body_geom_.positions[i] -= inset * offset_dirs_[i];
  }
  surface_geom_.bounce = bounce_;
  tint_depth_tolerance_ = 0.25f * p.height + offset;

  // The fur's horizon (render/curved_horizon.h): strands of the micropolygon height standing at
  // the tilt elevation.
  std::vector<float> lift;
  if (btf_ && desc_.btf.curved_horizon) {
    if (curvature_.empty())
      curvature_ = convex_curvature(objects_.mesh.positions, objects_.mesh.normals, objects_.mesh.triangles);
    const float h = p.height * std::sin(radians(desc_.tilt.elevation_deg));
    lift.resize(curvature_.size());
    for (size_t i = 0; i < lift.size(); ++i) lift[i] = pelt::horizon_lift(curvature_[i], h);
  }
  if (lift != horizon_lift_) {
    horizon_lift_ = std::move(lift);
    if (!point_shade_.empty()) build_point_shading();
  }
  surface_geom_.horizon_lift = horizon_lift_;
  update_fur_shadows();
}

void Scene::build_frames() {
  // Per-vertex BTF frame axis: the tilt field at each vertex projected onto the tangent plane.
  SurfacePoints verts;
  verts.resize(objects_.mesh.positions.size());
  std::vector<uint8_t> seen(objects_.mesh.positions.size(), 0);
  for (size_t f = 0; f < objects_.mesh.triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t vi = objects_.mesh.triangles[f][k];
      if (seen[vi]) continue;
      seen[vi] = 1;
      verts.triangle[vi] = uint32_t(f);
      verts.bary[vi] = Vec3(k == 0, k == 1, k == 2);
    }
  }
  for (size_t i = 0; i < verts.size(); ++i) {
    verts.position[i] = objects_.mesh.positions[i];
    verts.normal[i] = objects_.mesh.normals[i];
    verts.face_normal[i] = objects_.mesh.normals[i];
  }
  const TiltField field(objects_.mesh, desc_.tilt);
  frames_.positions = objects_.mesh.positions;
  frames_.normals = objects_.mesh.normals;
  frames_.uvs = objects_.mesh.uvs;
  frames_.triangles = objects_.mesh.triangles;
  frames_.x_axes.resize(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    const Vec3 n = objects_.mesh.normals[i];
    frames_.x_axes[i] = tangent_axis(tilt_from_field(field.at(verts, i), n, 0.0f), n);
  }
}

void Scene::build_point_shading() {
  point_shade_.resize(points_.size());
  parallel_for(points_.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      ShadePoint& sp = point_shade_[i];
      sp.p = points_.position[i];
      sp.n = points_.normal[i];
      sp.x_axis = tangent_axis(points_.tilt[i], sp.n);
      sp.uv = points_.has_uv ? points_.uv[i] : Vec2(0);
      // The per-vertex bounce and horizon at the point's barycentrics.
      const glm::uvec3 t = objects_.mesh.triangles[points_.triangle[i]];
      const Vec3 w = points_.bary[i];
      sp.bounce = bounce_.empty() ? Vec3(0) : w.x * bounce_[t.x] + w.y * bounce_[t.y] + w.z * bounce_[t.z];
      sp.horizon_lift = horizon_lift_.empty()
                            ? 0.0f
                            : w.x * horizon_lift_[t.x] + w.y * horizon_lift_[t.y] + w.z * horizon_lift_[t.z];
    }
  });
}

void Scene::resample(const SamplingDesc& sampling, const TiltDesc& tilt, ProgressRange progress) {
  check_tilt_desc(objects_.mesh, tilt, desc_.mesh.path.string());
  // What a frame keeps per point: the point, its shading, its micropolygon (and its keep flag),
  // its screen box and at least one tile entry. Refused up front, before sampling starts, with
  // the scene and the key to blame (sample_surface checks its own, smaller, share too).
  try {
    const std::string what = std::to_string(sampling.count) + " micropolygons";
    check_allocation(
        checked_mul(size_t(sampling.count), sizeof(Micropolygon) + 1 + sizeof(ShadePoint) + 64 + 32),
        what.c_str());
  } catch (const MemoryLimitError& e) {
    throw InputError(desc_.file.string(), std::string("sampling.count: ") + e.what());
  }
  const bool built = revisions_.points > 0;  // not the constructor's first sampling
  desc_.sampling = sampling;
  desc_.tilt = tilt;
  // Samples shaped by the maps, and the grooms' roots (scene_objects.cpp); a groom's size scale
  // is its strand length over the nominal micropolygon height.
  points_ = make_points(objects_, sampling, tilt, desc_.micropolygons.size * bounds_.length(),
                        desc_.file.string(), progress.part(0, 0.8));
  max_scale_ = 1;
  for (float s : points_.scale) max_scale_ = std::max(max_scale_, s);
  progress.at(0.9);
  build_point_shading();
  progress.at(1.0);
  ++revisions_.points;
  if (built) {
    // The BTF frames follow the tilt field.
    build_frames();
    derive();
    ++revisions_.geometry;
  }
}

void Scene::set_micropolygon_size(float size) {
  if (size == desc_.micropolygons.size) return;
  desc_.micropolygons.size = size;
  derive();
  build_bounce();         // the shadows' fur lift follows the size
  ++revisions_.geometry;  // the body's inset is a fraction of the size
  ++revisions_.points;    // the points' horizon and bounce
}

void Scene::set_thresholds(const std::vector<float>& thresholds) {
  PELT_CHECK(!thresholds.empty() && thresholds.size() <= kMaxThresholds) << thresholds.size();
  if (thresholds == desc_.pattern.thresholds) return;
  desc_.pattern.thresholds = thresholds;
  derive();
}

void Scene::set_composite(CompositeMode mode) {
  desc_.composite = mode;
}

void Scene::set_lights(const std::vector<LightDesc>& lights) {
  still_lights_ = lights;
  apply_lights(lights);
}

void Scene::apply_lights(const std::vector<LightDesc>& lights) {
  desc_.lights = lights;
  lights_ = make_lights(lights);
  build_shadows();
  build_environment();
  build_bounce();
  ++revisions_.lights;
}

void Scene::set_shadows_enabled(bool enabled) {
  if (enabled == desc_.shadows.enabled) return;
  desc_.shadows.enabled = enabled;
  build_shadows();
  build_bounce();
  ++revisions_.lights;
}

void Scene::set_fur_shadows(bool enabled) {
  if (enabled == desc_.shadows.fur) return;
  desc_.shadows.fur = enabled;
  update_fur_shadows();  // the bounce sees the body's shadows only
  ++revisions_.lights;
}

void Scene::set_bounce_enabled(bool enabled) {
  if (enabled == desc_.bounce.enabled) return;
  desc_.bounce.enabled = enabled;
  build_environment();  // the BTF's response serves the bounce
  build_bounce();
  ++revisions_.lights;
}

void Scene::set_curved_horizon(bool enabled) {
  if (enabled == desc_.btf.curved_horizon) return;
  desc_.btf.curved_horizon = enabled;
  derive();
  ++revisions_.geometry, ++revisions_.points;
}

void Scene::build_shadows() {
  const ShadowDesc& sd = desc_.shadows;
  const ShadowParams params{sd.filter_texels, sd.bias, sd.normal_offset};
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<ShadowMap>> kept;
  size_t light = 0;
  bool built = false;
  for (const LightDesc& d : desc_.lights) {
    if (d.type == LightType::Environment) continue;
    Light& l = lights_[light++];
    l.shadow = nullptr;
    if (!sd.enabled || !d.shadow) continue;
    auto same = std::find_if(shadow_maps_.begin(), shadow_maps_.end(),
                             [&](const std::unique_ptr<ShadowMap>& m) { return m && m->made_for(l); });
    if (same != shadow_maps_.end()) {
      kept.push_back(std::move(*same));
    } else {
      kept.push_back(std::make_unique<ShadowMap>(l, objects_.mesh.positions, objects_.mesh.triangles, bounds_,
                                                 sd.map_size, params));
      built = true;
    }
    if (!kept.back()->empty()) l.shadow = kept.back().get();
  }
  // Maps of lights that are gone (or off) are kept for the viewer to switch back cheaply.
  for (auto& m : shadow_maps_)
    if (m && kept.size() < 4) kept.push_back(std::move(m));
  shadow_maps_ = std::move(kept);
  update_fur_shadows();
  shadow_build_ms_ =
      built ? std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() : 0.0;
}

// Where fur grows (a unit), the lit receiver is the fur layer: the lookup is raised to the
// middle of the strands, so a crease the skin cannot see the light from still lights the fur
// standing out of it. Without a unit the receiver is the surface itself.
//
// The fur's deep opacity maps (render/fur_shadow.h) are made here too, for the maps of the lights
// that shine now: they depend on the points, the micropolygon size and the thresholds, which is
// what derive() follows. Splatting the strands takes about a millisecond.
void Scene::update_fur_shadows() {
  const float height = desc_.micropolygons.size * bounds_.length();
  const float lift = unit_ ? desc_.shadows.fur_lift * height : 0.0f;
  for (auto& m : shadow_maps_)
    if (m) m->set_lift(lift);
  // The points exist once the constructor has sampled them (its first build_shadows() comes before).
  const bool fur = unit_ && desc_.shadows.fur && points_.size() > 0;
  const auto t0 = std::chrono::steady_clock::now();
  bool made = false;
  std::vector<float> coverage;
  std::optional<UnitSelector> selector;
  if (fur)
    coverage = unit_view_coverage(*unit_, desc_.pattern.thresholds),
    selector.emplace(*unit_, desc_.unit.select);
  for (auto& m : shadow_maps_) {
    if (!m) continue;
    const auto l =
        std::find_if(lights_.begin(), lights_.end(), [&](const Light& x) { return x.shadow == m.get(); });
    if (!fur || l == lights_.end()) {
      if (m->fur()) m->set_fur(nullptr);  // kept for a light that is gone: made again when it is back
      continue;
    }
    m->set_fur(std::make_unique<FurOpacityMap>(
        m->camera(), height, fur_strands(points_, micropolygons_, *selector, coverage, *l)));
    made = true;
  }
  fur_shadow_build_ms_ =
      made ? std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() : 0.0;
}

void Scene::build_environment() {
  std::vector<LightDesc> entries;
  std::vector<const Image*> images;
  for (size_t i = 0; i < desc_.lights.size(); ++i) {
    const LightDesc& d = desc_.lights[i];
    if (d.type != LightType::Environment) continue;
    const Image* img = nullptr;
    if (d.environment == EnvironmentKind::Image) {
      auto it = env_images_.find(d.image);
      if (it == env_images_.end()) {
        try {
          it = env_images_.emplace(d.image, read_image(d.image)).first;  // gray or RGB; alpha unused
        } catch (const InputError& e) {
          throw InputError(e.file(), e.detail() + " (image of lights." + std::to_string(i) + " in " +
                                         desc_.file.string() + ")");
        }
      }
      img = &it->second;
    }
    entries.push_back(d);
    images.push_back(img);
  }
  environment_.reset();
  // The BTF's response to uniform light serves the bounce as well as the environment.
  if (btf_ && !env_response_ && (desc_.bounce.enabled || !entries.empty())) env_response_.emplace(*btf_);
  if (entries.empty()) return;
  environment_ = std::make_unique<Environment>(entries, images, desc_.camera.up);
}

// The body's albedo for the bounce: the BTF's response to uniform light (A / π: a white
// Lambertian surface would give 1), averaged over its texels and views; the bare body's
// Lambertian albedo (CpuRenderer's LambertShader) without a BTF. A unit without a BTF is drawn
// unlit (WhiteShader) and gets no bounce.
void Scene::build_bounce() {
  const bool before = !bounce_.empty();
  bounce_.clear();
  bounce_build_ms_ = 0;
  if (desc_.bounce.enabled && (btf_ || !unit_)) {
    const auto t0 = std::chrono::steady_clock::now();
    const Vec3 albedo = btf_ ? env_response_->mean_response() * (1.0f / kPi) : Vec3(0.8f);
    bounce_ = bounce_radiance(objects_.mesh.positions, objects_.mesh.normals, objects_.mesh.triangles,
                              lights_, environment_.get(), albedo, desc_.bounce.emitters);
    bounce_build_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  if (bounce_.empty() && !before) return;
  // Into the shading inputs, once they exist (the constructor samples and derives afterwards).
  if (!surface_geom_.positions.empty()) {
    surface_geom_.bounce = bounce_;
    ++revisions_.geometry;
  }
  if (!point_shade_.empty()) {
    build_point_shading();
    ++revisions_.points;
  }
}

Camera Scene::camera(int width, int height) const {
  return make_camera(desc_.camera, bounds_, width, height, camera_margin());
}

Camera Scene::orbit(float azimuth_deg, int width, int height) const {
  return orbit_camera(desc_.camera, bounds_, width, height, azimuth_deg, camera_margin());
}

Camera Scene::camera(const CameraDesc& cd, int width, int height) const {
  return make_camera(cd, bounds_, width, height, camera_margin());
}

Camera Scene::frame_camera(int frame, int width, int height) const {
  return animated_camera(desc_.animation, desc_.camera, bounds_, width, height, camera_margin(), frame);
}

void Scene::set_lights_for_camera(const Camera& cam) {
  if (!any_light_follows_camera(still_lights_)) return;
  // The still camera at cam's resolution: the rotation between the two does not depend on it.
  apply_lights(lights_for_camera(still_lights_, camera(cam.width, cam.height), cam));
}

}  // namespace pelt
