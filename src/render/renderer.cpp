#include <pelt/render/renderer.h>

#include <pelt/btf/pbtf.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/material/unit_storage.h>
#include <pelt/material/view_select.h>
#include <pelt/render/btf_shader.h>
#include <pelt/render/composite.h>
#include <pelt/render/shaders.h>
#include <pelt/render/unit_selector.h>
#include <pelt/sampling/tilt.h>

#include <bit>
#include <chrono>
#include <optional>

#include "pattern_raster.h"

namespace pelt {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// No unit: the builder is not run, but it needs a selector.
class NoSelector final : public ViewSelector {
 public:
  ImageChoice select(const Vec3&, const Vec3&, const Vec3&) const override { return {}; }
};

// Texture fetch for the pattern pass: trilinear from the unit's mip pyramids; blended views are
// combined premultiplied (gray · alpha), so a view where the strand is absent adds no gray.
struct UnitSampler {
  const UnitTexture* tex;
  // Per view and level, the support at `support_cutoff` (UnitTexture::support).
  const std::vector<std::vector<UnitTexture::UvBox>>* supports;
  float support_cutoff;
  // The union of the supports of the levels m's lookups read, for the smallest threshold.
  UnitTexture::UvBox support(const Micropolygon& m, float cutoff) const {
    if (cutoff != support_cutoff) return {};
    UnitTexture::UvBox b{1, 0, 1, 0};
    auto add = [&](const UnitTexture::UvBox& o) {
      if (!(o.u1 > o.u0 && o.v1 > o.v0)) return;
      b.u0 = std::min(b.u0, o.u0), b.u1 = std::max(b.u1, o.u1);
      b.v0 = std::min(b.v0, o.v0), b.v1 = std::max(b.v1, o.v1);
    };
    for (int i = 0; i < std::clamp<int>(m.images.count, 1, 3); ++i) {
      const UnitTexture::LevelChoice c = tex->levels_for(m.images.image[i], m.lod);
      const auto& levels = (*supports)[m.images.image[i]];
      add(levels[size_t(c.k)]);
      if (c.two) add(levels[size_t(c.k) + 1]);
    }
    return b;
  }
  struct Fetcher {
    UnitTexture::Fetcher view[3];
    float weight[3];
    int count;
    PELT_INLINE void operator()(float u, float v, float cutoff, float& ga, float& a) const {
      if (count == 1) return view[0](u, v, cutoff, ga, a);
      ga = a = 0.0f;
      float bound = 0.0f;  // the blend's alpha is at most its views' largest
      for (int i = 0; i < count; ++i) bound = std::max(bound, view[i].alpha_bound(u, v));
      if (bound + UnitTexture::kBoundMargin < cutoff) return;
      for (int i = 0; i < count; ++i) {
        float g1, a1;
        view[i](u, v, g1, a1);
        ga += weight[i] * g1, a += weight[i] * a1;
      }
    }
    // Four fetches, operator() lane by lane, bit for bit, each lane handed to each(i, ga, a) (see
    // UnitTexture::Fetcher::fetch4_each): batched for one view (the common case); for a blend,
    // each view's taps and bounds computed for the four lanes at once, and the lookups blended
    // for the lanes some view's bound passes (the blend's alpha bound is the largest of its
    // views': it passes where any of theirs does). A blend reports every lane asked for.
    template <class Each>
    PELT_INLINE void fetch4_each(F4 u, F4 v, float cutoff, int lanes, Each&& each) const {
      if (count == 1) return view[0].fetch4_each(u, v, cutoff, lanes, each);
      float ga[4], a[4];
      blend4(u, v, cutoff, lanes, ga, a);
      for (unsigned todo = unsigned(lanes); todo != 0; todo &= todo - 1) {
        const int i = std::countr_zero(todo);
        each(i, ga[i], a[i]);
      }
    }
    // Out of line, so that the single-view loop around fetch4_each stays small.
    [[gnu::noinline]] void blend4(F4 u, F4 v, float cutoff, int lanes, float ga[4], float a[4]) const {
      for (int i = 0; i < 4; ++i) ga[i] = a[i] = 0.0f;
      const int in = UnitTexture::Fetcher::inside4(u, v);
      UnitTexture::Fetcher::Taps4 t[3];
      int pass = 0;
      for (int j = 0; j < count; ++j) pass |= view[j].taps4(u, v, cutoff, t[j]);
      for (unsigned todo = unsigned(in & pass & lanes); todo != 0; todo &= todo - 1) {
        const int i = std::countr_zero(todo);
        float g = 0.0f, al = 0.0f;
        for (int j = 0; j < count; ++j) {
          const F4 s = view[j].sample4(t[j], i);
          g += weight[j] * s[0], al += weight[j] * s[1];
        }
        ga[i] = g, a[i] = al;
      }
    }
  };
  Fetcher prepare(const Micropolygon& m) const {
    Fetcher f;
    f.count = std::clamp<int>(m.images.count, 1, 3);
    for (int i = 0; i < f.count; ++i) {
      f.view[i] = tex->fetcher(m.images.image[i], m.lod);
      f.weight[i] = m.images.weight[i];
    }
    return f;
  }
};

// Alpha-weighted mean gray of a unit's images: the colour of the fur "between strands".
float mean_unit_gray(const MaterialUnit& unit) {
  double ga = 0, a = 0;
  for (const UnitView& view : unit.views) {
    const auto& d = view.image.data();
    for (size_t i = 0; i + 1 < d.size(); i += 2) ga += double(d[i]) * d[i + 1], a += d[i + 1];
  }
  return a > 0 ? float(ga / a) : 0.5f;
}

}  // namespace

Renderer::~Renderer() = default;

Renderer::Renderer(SceneDesc desc, bool show_progress) : desc_(std::move(desc)) {
  // A stage of the loading, reported when asked for.
  auto stage = [&](const std::string& label, auto&& work) {
    std::optional<Progress> p;
    if (show_progress) p.emplace(label, 0, Progress::Lines::End);
    work();
  };
  stage("loading the mesh " + desc_.mesh.path.filename().string(),
        [&] { mesh_ = load_mesh(desc_.mesh.path, MeshOptions{desc_.mesh.crease_deg}); });
  bounds_ = mesh_.bounds();
  check_tilt_desc(mesh_, desc_.tilt, desc_.mesh.path.string());
  if (!desc_.unit.path.empty())
    stage("loading the unit " + desc_.unit.path.filename().string(),
          [&] { unit_ = load_unit(desc_.unit.path); });
  if (!desc_.btf.path.empty())
    stage("loading the BTF " + desc_.btf.path.filename().string(), [&] { btf_ = read_pbtf(desc_.btf.path); });
  lights_ = make_lights(desc_.lights);
  if (btf_)
    shader_ = std::make_unique<BtfShader>(*btf_, lights_, desc_.btf.uv_scale, desc_.exposure);
  else if (unit_)
    shader_ = std::make_unique<WhiteShader>();
  else
    shader_ = std::make_unique<LambertShader>(lights_);
  if (unit_)
    selector_ = std::make_unique<UnitSelector>(*unit_, desc_.unit.select);
  else
    selector_ = std::make_unique<NoSelector>();

  const MicropolygonDesc& md = desc_.micropolygons;
  params_.height = md.size * bounds_.length();
  float aspect = md.aspect;
  if (unit_ && aspect <= 0) aspect = unit_->views.front().aspect;
  if (aspect <= 0) aspect = 0.5f;
  params_.width = aspect * params_.height;
  params_.switch_rad = radians(md.switch_deg);
  params_.blend_rad = radians(md.blend_deg);
  params_.anchor = md.anchor;
  params_.cull_backfacing = md.cull_backfacing;
  if (unit_) {
    params_.root_v = unit_->views.front().root.y;
    params_.image_width = unit_->views.front().image.width();
    params_.image_height = unit_->views.front().image.height();
  }
  pattern_.thresholds = desc_.pattern.thresholds;
  pattern_.single_traversal = desc_.pattern.single_traversal;
  pattern_.base_gray = desc_.pattern.body_gray;
  if (unit_ && std::isnan(pattern_.base_gray)) pattern_.base_gray = 0.5f * mean_unit_gray(*unit_);

  if (unit_) {
    std::optional<Progress> p;
    if (show_progress)
      p.emplace("sampling " + std::to_string(desc_.sampling.count) + " points", 1000, Progress::Lines::End);
    resample(desc_.sampling, desc_.tilt, p ? ProgressRange{&*p} : ProgressRange{});
  }
  build_geometry();
}

void Renderer::resample(const SamplingDesc& sampling, const TiltDesc& tilt, ProgressRange progress) {
  check_tilt_desc(mesh_, tilt, desc_.mesh.path.string());
  desc_.sampling = sampling;
  desc_.tilt = tilt;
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
  points_ = sample_surface(mesh_, sampling, desc_.file.string(), progress.part(0, 0.8));
  compute_tilts(mesh_, tilt, points_);
  progress.at(0.9);
  build_point_shading();
  progress.at(1.0);
}

void Renderer::set_lights(const std::vector<LightDesc>& lights) {
  desc_.lights = lights;
  lights_ = make_lights(lights);
  if (btf_)
    shader_ = std::make_unique<BtfShader>(*btf_, lights_, desc_.btf.uv_scale, desc_.exposure);
  else if (!unit_)
    shader_ = std::make_unique<LambertShader>(lights_);
}

void Renderer::build_geometry() {
  // Per-vertex BTF frame axis: the tilt field at each vertex projected onto the tangent plane.
  SurfacePoints verts;
  verts.resize(mesh_.positions.size());
  std::vector<uint8_t> seen(mesh_.positions.size(), 0);
  for (size_t f = 0; f < mesh_.triangles.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t vi = mesh_.triangles[f][k];
      if (seen[vi]) continue;
      seen[vi] = 1;
      verts.triangle[vi] = uint32_t(f);
      verts.bary[vi] = Vec3(k == 0, k == 1, k == 2);
    }
  }
  for (size_t i = 0; i < verts.size(); ++i) {
    verts.position[i] = mesh_.positions[i];
    verts.normal[i] = mesh_.normals[i];
    verts.face_normal[i] = mesh_.normals[i];
  }
  const TiltField field(mesh_, desc_.tilt);
  body_geom_.positions = mesh_.positions;
  body_geom_.normals = mesh_.normals;
  body_geom_.uvs = mesh_.uvs;
  body_geom_.triangles = mesh_.triangles;
  body_geom_.x_axes.resize(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    const Vec3 n = mesh_.normals[i];
    body_geom_.x_axes[i] = tangent_axis(tilt_from_field(field.at(verts, i), n, 0.0f), n);
  }
  const float offset = desc_.btf.offset * bounds_.length();
  const float inset = desc_.micropolygons.prepass_inset * params_.height;
  separate_prepass_ = offset != 0 || inset != 0;
  surface_geom_ = body_geom_;
  // Vertices at one position (a uv seam, a crease) move alike, so neither surface tears open.
  const std::vector<Vec3> push = offset_directions(mesh_);
  for (size_t i = 0; i < mesh_.positions.size(); ++i) {
    surface_geom_.positions[i] += offset * push[i];
    body_geom_.positions[i] -= inset * push[i];
  }
}

void Renderer::build_point_shading() {
  point_shade_.resize(points_.size());
  parallel_for(points_.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      ShadePoint& sp = point_shade_[i];
      sp.p = points_.position[i];
      sp.n = points_.normal[i];
      sp.x_axis = tangent_axis(points_.tilt[i], sp.n);
      sp.uv = points_.has_uv ? points_.uv[i] : Vec2(0);
    }
  });
}

Camera Renderer::camera(int width, int height) const {
  return make_camera(desc_.camera, bounds_, width, height, desc_.micropolygons.size);
}

Camera Renderer::orbit(float azimuth_deg, int width, int height) const {
  return orbit_camera(desc_.camera, bounds_, width, height, azimuth_deg, desc_.micropolygons.size);
}

Frame Renderer::render(const Camera& cam) {
  Frame f;
  render(cam, f);
  return f;
}

void Renderer::render(const Camera& cam, Frame& f) {
  f.timings = {};
  f.micropolygons = 0;
  f.tints_computed_at_point = 0;
  const auto t_start = Clock::now();
  SurfaceLayer layer;
  layer.color = std::move(f.surface);
  layer.depth = std::move(surface_depth_);
  const DepthImage* prepass = nullptr;
  if (unit_ && desc_.micropolygons.depth_prepass) prepass = separate_prepass_ ? &prepass_ : &layer.depth;
  const bool per_image = unit_ && desc_.composite == CompositeMode::PerImage;
  // The stages as jobs. The surface pass, the depth prepass and the micropolygon build need
  // nothing of each other; the pattern pass needs the build and the prepass, and the surface
  // layer only per image (the tints) or when the prepass is the surface's own depth. Jobs that
  // may run concurrently do (parallel_invoke), so each one's serial parts (set-up, binning) and
  // last tiles overlap the others' work; each stage's time is its own span, so they add up to
  // more than the frame.
  double surface_done_ms = 0, prepass_done_ms = 0;
  auto run_surface = [&] {
    // The surface's depth is read as the prepass (no separate one) and by the per-image tints.
    const bool need_depth = prepass == &layer.depth || per_image;
    surface_pass(cam, surface_geom_, *shader_, mesh_scratch_, layer, 64, desc_.btf.shading_rate, need_depth);
    surface_done_ms = ms_since(t_start);
  };
  auto run_prepass = [&] {
    if (prepass != &prepass_) return;
    depth_pass(cam, body_geom_, prepass_scratch_, prepass_);
    prepass_done_ms = ms_since(t_start);
  };
  auto run_build = [&] {
    if (!unit_) return;
    const auto t0 = Clock::now();
    build_micropolygons(points_.position.data(), points_.normal.data(), points_.tilt.data(), points_.size(),
                        cam, params_, *selector_, mps_);
    f.micropolygons = mps_.size();
    f.timings.build_ms = ms_since(t0);
  };
  std::vector<Vec3> tints;
  auto run_pattern = [&] {
    const auto t0 = Clock::now();
    const float cutoff = *std::min_element(pattern_.thresholds.begin(), pattern_.thresholds.end());
    if (cutoff != support_cutoff_) {
      const UnitTexture& tex = unit_->texture;
      supports_.assign(size_t(tex.view_count()), {});
      for (int v = 0; v < tex.view_count(); ++v)
        for (int k = 0; k < tex.level_count(v); ++k)
          supports_[size_t(v)].push_back(tex.support(v, k, cutoff));
      support_cutoff_ = cutoff;
    }
    pattern_pass(cam, mps_, UnitSampler{&unit_->texture, &supports_, support_cutoff_},
                 per_image ? tints.data() : nullptr, prepass, pattern_, pattern_scratch_, f.pattern,
                 &layer.color);
    f.timings.pattern_ms = ms_since(t0);
  };
  if (unit_ && !per_image && prepass != &layer.depth) {
    parallel_invoke({run_surface, [&] {
                       parallel_invoke({run_prepass, run_build});
                       run_pattern();
                     }});
  } else {
    parallel_invoke({run_surface, run_prepass, run_build});
    if (per_image) {
      const auto t0 = Clock::now();
      tints = per_image_tints(cam, mps_, layer, *shader_, point_shade_, tint_depth_tolerance(),
                              &f.tints_computed_at_point);
      f.timings.composite_ms = ms_since(t0);
    }
    if (unit_) run_pattern();
  }
  f.timings.surface_ms = std::max(surface_done_ms, prepass_done_ms);
  if (unit_) {
    const auto t0 = Clock::now();
    if (per_image)
      composite_over(f.pattern, desc_.image.background, f.final);
    else
      composite_per_pixel(layer.color, f.pattern, desc_.image.background, f.final);
    f.timings.composite_ms += ms_since(t0);
  } else {
    f.pattern = Image();
    const auto t0 = Clock::now();
    composite_over(layer.color, desc_.image.background, f.final);
    f.timings.composite_ms = ms_since(t0);
  }
  f.surface = std::move(layer.color);
  surface_depth_ = std::move(layer.depth);
  f.timings.total_ms = ms_since(t_start);
}

}  // namespace pelt
