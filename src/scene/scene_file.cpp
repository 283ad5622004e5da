#include <pelt/scene/scene_desc.h>

#include "object_file.h"

#include <pelt/core/error.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/json_reader.h>
#include <pelt/scene/animation.h>

#include <unistd.h>

#include <limits>
#include <memory>
#include <optional>

namespace fs = std::filesystem;

namespace pelt {
namespace {

constexpr int64_t kMaxI = std::numeric_limits<int64_t>::max();

// Largest micropolygon count accepted by the parser; the memory ceiling refuses what won't fit.
constexpr int64_t kMaxCount = int64_t(1) << 40;

void read_sampling(JsonReader r, SamplingDesc& d) {
  d.count = r.integer("count", d.count, 1, kMaxCount);
  d.method = r.enumeration("method", d.method, kSamplingMethodNames);
  d.seed = uint64_t(r.integer("seed", int64_t(d.seed), 0, kMaxI));
  r.finish();
}

void read_tilt(JsonReader r, TiltDesc& d) {
  d.mode = r.enumeration("mode", d.mode, kTiltModeNames);
  if (auto v = r.direction("direction")) d.direction = *v;
  if (auto p = r.vec3("point")) d.point = *p;
  d.elevation_deg = float(r.number("elevation_deg", d.elevation_deg, 0.0, 90.0));
  d.jitter_deg = float(r.number("jitter_deg", d.jitter_deg, 0.0, 90.0));
  d.seed = uint64_t(r.integer("seed", int64_t(d.seed), 0, kMaxI));
  r.finish();
}

void read_micropolygons(JsonReader r, MicropolygonDesc& d) {
  d.size = float(r.number("size", d.size, 1e-6, 10.0));
  d.aspect = float(r.number("aspect", d.aspect, 0.0, 100.0));
  d.anchor = r.enumeration("anchor", d.anchor, kAnchorNames);
  d.switch_deg = float(r.number("switch_deg", d.switch_deg, 0.0, 80.0));
  d.blend_deg = float(r.number("blend_deg", d.blend_deg, 0.0, 30.0));
  d.cull_backfacing = r.boolean("cull_backfacing", d.cull_backfacing);
  d.cull_margin_deg = float(r.number("cull_margin_deg", d.cull_margin_deg, 0.0, 90.0));
  d.depth_prepass = r.boolean("depth_prepass", d.depth_prepass);
  d.prepass_inset = float(r.number("prepass_inset", d.prepass_inset, 0.0, 4.0));
  r.finish();
}

void read_unit(JsonReader r, UnitDesc& d) {
  d.path = r.file_path("path");
  d.select = r.enumeration("select", d.select, kUnitSelectNames);
  d.normalize = r.enumeration("normalize", d.normalize, kUnitNormalizeNames);
  r.finish();
}

void read_pattern(JsonReader r, PatternDesc& d) {
  std::vector<double> def(d.thresholds.begin(), d.thresholds.end());
  const auto t = r.numbers("thresholds", def, 1e-3, 1.0, 1);
  if (t.size() > kMaxThresholds)
    r.fail("thresholds", "at most " + std::to_string(kMaxThresholds) + " thresholds");
  d.thresholds.assign(t.begin(), t.end());
  d.single_traversal = r.boolean("single_traversal", d.single_traversal);
  d.threshold_jitter = float(r.number("threshold_jitter", d.threshold_jitter, 0.0, 0.5));
  d.mip_level = r.enumeration("mip_level", d.mip_level, kMipLevelNames);
  d.mip_sharpen = float(r.number("mip_sharpen", d.mip_sharpen, 0.0, kMaxSharpen));
  d.body_gray = float(r.number("body_gray", d.body_gray, -1.0, 1.0));
  d.local_mean = float(r.number("local_mean", d.local_mean, 0.0, 4.0));
  r.finish();
}

void read_btf(JsonReader r, BtfDesc& d) {
  d.path = r.file_path("path");
  d.offset = float(r.number("offset", d.offset, 0.0, 1.0));
  d.uv_scale = float(r.number("uv_scale", d.uv_scale, 1e-6, 1e6));
  d.shading_rate = int(r.integer("shading_rate", d.shading_rate, 1, 8));
  d.below_horizon_deg = float(r.number("below_horizon_deg", d.below_horizon_deg, 0.0, 60.0));
  d.curved_horizon = r.boolean("curved_horizon", d.curved_horizon);
  if (d.shading_rate != 1 && d.shading_rate != 2 && d.shading_rate != 4 && d.shading_rate != 8)
    r.fail("shading_rate", "1, 2, 4 or 8");
  r.finish();
}

std::optional<Vec3> read_color(JsonReader& r, const char* key) {
  auto c = r.vec3(key);
  if (c && (c->x < 0 || c->y < 0 || c->z < 0)) r.fail(key, "non-negative RGB");
  return c;
}

// An environment entry: `color`, or a sky (`zenith`, `horizon`, `ground`), or an `image`.
void read_environment(JsonReader& r, LightDesc& d) {
  const bool image = r.has("image"), sky = r.has("zenith") || r.has("horizon") || r.has("ground");
  if (image && sky) r.fail("image", "no image beside a sky's zenith, horizon or ground (one or the other)");
  if ((image || sky) && r.has("color"))
    r.fail("color", std::string("no color beside ") +
                        (image ? "an image" : "a sky's zenith, horizon or ground") +
                        " (intensity scales it)");
  if (image) {
    d.environment = EnvironmentKind::Image;
    d.image = r.file_path("image");
    if (d.image.empty()) r.fail("image", "an .hdr or .exr image path");
  } else if (sky) {
    d.environment = EnvironmentKind::Sky;
    if (auto c = read_color(r, "zenith")) d.zenith = *c;
    if (auto c = read_color(r, "horizon")) d.horizon = *c;
    d.ground = d.horizon;
    if (auto c = read_color(r, "ground")) d.ground = *c;
  } else {
    d.environment = EnvironmentKind::Constant;
    if (auto c = read_color(r, "color")) d.color = *c;
  }
  d.rotation_deg = float(r.number("rotation_deg", d.rotation_deg, -3600.0, 3600.0));
  d.intensity = float(r.number("intensity", d.intensity, 0.0, 1e6));
}

LightDesc read_light(JsonReader r) {
  LightDesc d;
  d.type = r.enumeration("type", d.type, kLightTypeNames);
  if (d.type == LightType::Environment) {
    if (r.has("follow_camera"))
      r.fail("follow_camera", "a directional or point light (an environment does not follow the camera)");
    read_environment(r, d);
    r.finish();
    return d;
  }
  if (auto v = r.direction("direction"))
    d.direction = *v;
  else
    d.direction = glm::normalize(d.direction);
  if (auto p = r.vec3("position")) d.position = *p;
  if (auto c = read_color(r, "color")) d.color = *c;
  d.follow_camera = r.boolean("follow_camera", d.follow_camera);
  d.shadow = r.boolean("shadow", d.shadow);
  r.finish();
  return d;
}

// The scene-level "shadows" section (render/shadow_map.h).
void read_shadows(JsonReader r, ShadowDesc& d) {
  d.enabled = r.boolean("enabled", d.enabled);
  d.fur = r.boolean("fur", d.fur);
  d.map_size = int(r.integer("map_size", d.map_size, 16, 8192));
  d.filter_texels = float(r.number("filter_texels", d.filter_texels, 0.0, 8.0));
  d.bias = float(r.number("bias", d.bias, 0.0, 100.0));
  d.normal_offset = float(r.number("normal_offset", d.normal_offset, 0.0, 100.0));
  d.fur_lift = float(r.number("fur_lift", d.fur_lift, 0.0, 2.0));
  r.finish();
}

// The scene-level "bounce" section (render/bounce.h).
void read_bounce(JsonReader r, BounceDesc& d) {
  d.enabled = r.boolean("enabled", d.enabled);
  d.emitters = int(r.integer("emitters", d.emitters, 1, 1 << 20));
  r.finish();
}

void read_camera(JsonReader r, CameraDesc& d) {
  d.projection = r.enumeration("projection", d.projection, kProjectionNames);
  d.eye = r.vec3("eye");
  d.target = r.vec3("target");
  if (auto u = r.direction("up")) d.up = *u;
  d.fov_deg = float(r.number("fov_deg", d.fov_deg, 1.0, 170.0));
  d.ortho_height = float(r.number("ortho_height", d.ortho_height, 0.0, 1e9));
  d.azimuth_deg = float(r.number("azimuth_deg", d.azimuth_deg, -3600.0, 3600.0));
  d.elevation_deg = float(r.number("elevation_deg", d.elevation_deg, -89.0, 89.0));
  d.distance = float(r.number("distance", d.distance, 0.0, 1e9));
  if (d.eye && d.target && glm::length(*d.eye - *d.target) < 1e-9f)
    r.fail("eye", "an eye position away from the target");
  r.finish();
}

void read_image(JsonReader r, ImageDesc& d) {
  d.width = int(r.integer("width", d.width, 1, 16384));
  d.height = int(r.integer("height", d.height, 1, 16384));
  if (r.is_string("background")) {
    if (r.string("background", "") != "transparent")
      r.fail("background", "\"transparent\" or an RGB or RGBA array");
    d.background = Vec4(0);
  } else if (r.has("background")) {
    // An RGB or RGBA array, linear.
    const auto bg = r.numbers("background", {}, 0.0, 1e6, 3);
    if (bg.size() > 4) r.fail("background", "\"transparent\" or an RGB or RGBA array");
    d.background = Vec4(float(bg[0]), float(bg[1]), float(bg[2]), bg.size() == 4 ? float(bg[3]) : 1.0f);
  }
  r.finish();
}

SceneDesc build(const Json& doc, const std::string& file, const fs::path& base_dir,
                std::shared_ptr<const std::set<std::string>> overridden) {
  SceneDesc s;
  s.file = file;
  JsonReader r(doc, file, "", base_dir, overridden);
  read_objects(r, s);  // mesh, or objects (object_file.cpp)
  read_sampling(r.object("sampling"), s.sampling);
  read_tilt(r.object("tilt"), s.tilt);
  read_micropolygons(r.object("micropolygons"), s.micropolygons);
  read_unit(r.object("unit"), s.unit);
  read_pattern(r.object("pattern"), s.pattern);
  read_btf(r.object("btf"), s.btf);
  if (r.has("lights")) {
    s.lights.clear();
    for (auto& l : r.object_array("lights")) s.lights.push_back(read_light(l));
  }
  read_shadows(r.object("shadows"), s.shadows);
  read_bounce(r.object("bounce"), s.bounce);
  read_camera(r.object("camera"), s.camera);
  read_image(r.object("image"), s.image);
  read_animation(r.object("animation"), s.animation);
  s.composite = r.enumeration("composite", s.composite, kCompositeModeNames);
  s.exposure = float(r.number("exposure", s.exposure, 0.0, 1e6));
  r.string("description", "");  // free text for people, ignored
  r.finish();
  return s;
}

}  // namespace

SceneDesc parse_scene_text(const std::string& text, const std::string& file, const fs::path& base_dir,
                           const std::vector<std::string>& overrides) {
  Json doc = parse_json(text, file);
  if (!doc.is_object())
    throw InputError(file, "expected a JSON object at the top level, got " + describe_json(doc));
  auto overridden = std::make_shared<std::set<std::string>>();
  for (const std::string& o : overrides) {
    apply_override(doc, o);
    overridden->insert(o.substr(0, o.find('=')));
  }
  return build(doc, file, base_dir, overridden);
}

SceneDesc parse_scene(const fs::path& file, const std::vector<std::string>& overrides) {
  const std::string text = read_file(file);
  fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  return parse_scene_text(text, file.string(), dir, overrides);
}

namespace {
// A bundled file (a path inside the source tree), beside the executable's install prefix or in the
// source tree; empty when neither has it.
fs::path find_bundled(const fs::path& relative) {
  std::vector<fs::path> candidates;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / "../share/pelt" / relative);
    candidates.push_back(exe.parent_path() / ".." / relative);
  }
  candidates.push_back(fs::path(PELT_SOURCE_DIR) / relative);
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) return c.lexically_normal();
  }
  return {};
}
}  // namespace

fs::path default_scene_path() {
  fs::path p = find_bundled("examples/bunny_fur.json");
  if (p.empty()) throw InputError("examples/bunny_fur.json", "the bundled default scene was not found");
  return p;
}

fs::path bundled_environment_path() {
  return find_bundled("data/environments/sky_glow.hdr");
}

}  // namespace pelt
