#include <pelt/scene/cpu_renderer.h>

#include <pelt/core/parallel.h>
#include <pelt/render/btf_shader.h>
#include <pelt/render/composite.h>
#include <pelt/render/shaders.h>
#include <pelt/render/unit_selector.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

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

// The surface pass's depth ([0, 1], glm's projection mapped) as distance along the view direction.
void linear_depth(const Camera& cam, const DepthImage& d, Image& out) {
  out.reshape(d.width(), d.height(), 1);
  const float n = cam.near_plane, f = cam.far_plane;
  for (size_t i = 0; i < d.data().size(); ++i) {
    const float z = d.data()[i];
    if (!std::isfinite(z)) {
      out.data()[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    out.data()[i] = cam.orthographic() ? n + z * (f - n) : 2 * n * f / (f + n - (2 * z - 1) * (f - n));
  }
}

// Per-point tints (a colour map): per image they multiply each micropolygon's tint; per pixel they
// become its tint, so the pattern layer is RGB (the unit's gray times the tint) and the surface
// multiplies it as it multiplies the gray.
void apply_point_tints(const std::vector<Micropolygon>& mps, const std::vector<Vec3>& point_tints,
                       bool per_image, std::vector<Vec3>& tints) {
  if (!per_image) tints.assign(mps.size(), Vec3(1));
  for (size_t k = 0; k < mps.size(); ++k) tints[k] *= point_tints[mps[k].id];
}

// The shading normal as the colour: the normal layer (Frame::normal), exact per pixel.
class NormalShader final : public SurfaceShader {
 public:
  Vec3 shade(const ShadePoint& sp, const Vec3&) const override { return sp.n; }
};

void normal_layer(const Camera& cam, const Scene& sc, Image& out) {
  SurfaceLayer layer;
  MeshRasterScratch scratch;
  surface_pass(cam, sc.surface_geometry(), NormalShader{}, scratch, layer, 64, 1, false);
  out.reshape(layer.color.width(), layer.color.height(), 3);
  for (size_t i = 0; i < out.pixel_count(); ++i) {
    const float* c = layer.color.data().data() + 4 * i;
    for (int k = 0; k < 3; ++k) out.data()[3 * i + size_t(k)] = c[3] > 0 ? c[k] : 0.0f;
  }
}

// The point id layer (Frame::point_id), from two pattern passes at the one threshold 0.5: one with
// each micropolygon tinted by its point's index + 2, one untinted. The pass writes the drawn
// texel's gray times its micropolygon's tint, so their ratio is the tint (rounded: the relative
// error of a float product and quotient is a few ulp, far below 0.5 for any index below 2^22);
// the body between strands (untinted) gives 1 and no micropolygon gives 0, both read as -1.
void point_id_layer(const Camera& cam, const Scene& sc, const std::vector<Micropolygon>& mps,
                    const DepthImage* prepass, Image& out) {
  PatternParams params = sc.pattern();
  params.thresholds = {0.5f};
  params.threshold_jitter = 0;
  std::vector<Vec3> ids(mps.size()), ones(mps.size(), Vec3(1));
  for (size_t k = 0; k < mps.size(); ++k) ids[k] = Vec3(float(mps[k].id) + 2.0f);
  UnitSupports supports;
  PatternScratch scratch;
  Image tinted, plain;
  unit_pattern_pass(cam, mps, sc.unit()->texture, supports, ids.data(), prepass, params, scratch, tinted);
  unit_pattern_pass(cam, mps, sc.unit()->texture, supports, ones.data(), prepass, params, scratch, plain);
  out.reshape(plain.width(), plain.height(), 1);
  const size_t n = size_t(plain.channels());
  for (size_t i = 0; i < out.pixel_count(); ++i) {
    const float a = tinted.data()[n * i], b = plain.data()[n * i];
    const float id = b > 0 && plain.data()[n * i + n - 1] > 0 ? std::round(a / b) : 0.0f;
    out.data()[i] = id >= 2 ? id - 2 : -1.0f;
  }
}

// The pattern's local mean (pattern.local_mean), started for a per-pixel frame with an untinted
// (gray) pattern: the pattern pass sums its blocks tile by tile and finishes it, the composite
// applies it. Null when the scene has none (or its blocks would be under 1.5 pixels).
LocalMean* start_local_mean(const Scene& sc, const Camera& cam, LocalMean& local) {
  const int block =
      local_mean_block_for(cam, sc.bounds(), sc.micropolygons().height, sc.desc().pattern.local_mean);
  if (block <= 0) return nullptr;
  local.start(cam.width, cam.height, block);
  return &local;
}

// The last stage: the pattern over the surface layer (per pixel: their product; per image: the
// tinted pattern alone), or the surface alone without a unit, over the background.
void composite_frame(const Scene& sc, const Camera& cam, bool per_image, const Image& surface, Frame& f,
                     const LocalMean* local) {
  const Vec4& background = sc.desc().image.background;
  const auto t0 = Clock::now();
  if (!sc.unit()) {
    f.pattern = Image();
    composite_over(surface, background, f.final);
    f.timings.composite_ms = ms_since(t0);
    return;
  }
  if (per_image) {
    composite_over(f.pattern, background, f.final);
  } else {
    const float height = sc.micropolygons().height;
    const int fill = fill_radius_for(cam, sc.bounds(), height);
    if (local)  // the pattern over its local mean, in place: the layer written out is the one multiplied
      composite_per_pixel(surface, f.pattern, *local, background, f.final, fill);
    else
      composite_per_pixel(surface, f.pattern, background, f.final, fill);
  }
  f.timings.composite_ms += ms_since(t0);
}

}  // namespace

CpuRenderer::CpuRenderer(const Scene& scene) : scene_(scene) {
  make_shader();
  if (scene_.unit())
    selector_ = std::make_unique<UnitSelector>(*scene_.unit(), scene_.desc().unit.select);
  else
    selector_ = std::make_unique<NoSelector>();
}

CpuRenderer::~CpuRenderer() = default;

void CpuRenderer::make_shader() {
  const SceneDesc& d = scene_.desc();
  if (scene_.btf())
    shader_ = std::make_unique<BtfShader>(*scene_.btf(), scene_.lights(), d.btf.uv_scale, d.exposure,
                                          scene_.environment(), scene_.env_response());
  else if (scene_.unit())
    shader_ = std::make_unique<WhiteShader>();
  else
    shader_ = std::make_unique<LambertShader>(scene_.lights(), 0.8f, 0.08f, scene_.environment());
  lights_revision_ = scene_.revisions().lights;
}

// The layers only production outputs ask for (Frame::want_normal, want_point_id).
void CpuRenderer::render_extra_layers(const Camera& cam, const DepthImage* prepass, Frame& f) {
  if (f.want_normal)
    normal_layer(cam, scene_, f.normal);
  else
    f.normal = Image();
  if (f.want_point_id && scene_.unit())
    point_id_layer(cam, scene_, mps_, prepass, f.point_id);
  else
    f.point_id = Image();
}

void CpuRenderer::render(const Camera& cam, Frame& f) {
  const Scene& sc = scene_;
  if (sc.revisions().lights != lights_revision_) make_shader();
  const SceneDesc& desc = sc.desc();
  const bool has_unit = sc.unit() != nullptr;
  f.timings = {};
  f.micropolygons = 0;
  f.tints_computed_at_point = 0;
  const auto t_start = Clock::now();
  SurfaceLayer layer;
  layer.color = std::move(f.surface);
  layer.depth = std::move(surface_depth_);
  const DepthImage* prepass = nullptr;
  if (has_unit && desc.micropolygons.depth_prepass)
    prepass = sc.separate_prepass() ? &prepass_ : &layer.depth;
  const bool per_image = has_unit && desc.composite == CompositeMode::PerImage;
  // The stages as jobs. The surface pass, the depth prepass and the micropolygon build need
  // nothing of each other; the pattern pass needs the build and the prepass, and the surface
  // layer only per image (the tints) or when the prepass is the surface's own depth. Jobs that
  // may run concurrently do (parallel_invoke), so each one's serial parts (set-up, binning) and
  // last tiles overlap the others' work; each stage's time is its own span, so they add up to
  // more than the frame.
  double surface_done_ms = 0, prepass_done_ms = 0;
  auto run_surface = [&] {
    // The surface's depth is read as the prepass (no separate one) and by the per-image tints.
    const bool need_depth = prepass == &layer.depth || per_image || f.want_depth;
    surface_pass(cam, sc.surface_geometry(), *shader_, mesh_scratch_, layer, 64, desc.btf.shading_rate,
                 need_depth);
    surface_done_ms = ms_since(t_start);
  };
  auto run_prepass = [&] {
    if (prepass != &prepass_) return;
    depth_pass(cam, sc.body_geometry(), prepass_scratch_, prepass_);
    prepass_done_ms = ms_since(t_start);
  };
  auto run_build = [&] {
    if (!has_unit) return;
    const auto t0 = Clock::now();
    const SurfacePoints& pts = sc.points();
    build_micropolygons(pts.position.data(), pts.normal.data(), pts.tilt.data(), pts.size(), cam,
                        sc.micropolygons(), *selector_, mps_, pts.scale.empty() ? nullptr : pts.scale.data());
    f.micropolygons = mps_.size();
    f.timings.build_ms = ms_since(t0);
  };
  std::vector<Vec3> tints;
  const bool point_tints = has_unit && !sc.points().tint.empty();
  LocalMean* local =
      has_unit && !per_image && !point_tints ? start_local_mean(sc, cam, local_mean_) : nullptr;
  auto run_pattern = [&] {
    const auto t0 = Clock::now();
    if (point_tints) apply_point_tints(mps_, sc.points().tint, per_image, tints);
    // The body between strands is tinted by the surface layer per image only.
    unit_pattern_pass(cam, mps_, sc.unit()->texture, supports_,
                      per_image || point_tints ? tints.data() : nullptr, prepass, sc.pattern(),
                      pattern_scratch_, f.pattern, per_image ? &layer.color : nullptr, local);
    f.timings.pattern_ms = ms_since(t0);
  };
  if (has_unit && !per_image && prepass != &layer.depth) {
    parallel_invoke({run_surface, [&] {
                       parallel_invoke({run_prepass, run_build});
                       run_pattern();
                     }});
  } else {
    parallel_invoke({run_surface, run_prepass, run_build});
    if (per_image) {
      const auto t0 = Clock::now();
      tints = per_image_tints(cam, mps_, layer, *shader_, sc.point_shading(), sc.tint_depth_tolerance(),
                              &f.tints_computed_at_point);
      f.timings.composite_ms = ms_since(t0);
    }
    if (has_unit) run_pattern();
  }
  f.timings.surface_ms = std::max(surface_done_ms, prepass_done_ms);
  composite_frame(sc, cam, per_image, layer.color, f, local);
  render_extra_layers(cam, prepass, f);
  f.surface = std::move(layer.color);
  if (f.want_depth) linear_depth(cam, layer.depth, f.depth);
  surface_depth_ = std::move(layer.depth);
  f.timings.total_ms = ms_since(t_start);
}

}  // namespace pelt
