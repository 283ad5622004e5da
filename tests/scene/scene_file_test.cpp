#include <pelt/core/error.h>
#include <pelt/geometry/mesh.h>
#include <pelt/scene/scene_desc.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace fs = std::filesystem;

namespace pelt {
namespace {

std::string error_of(const std::string& json, const std::vector<std::string>& sets = {}) {
  try {
    parse_scene_text(json, "scene.json", "/base", sets);
  } catch (const InputError& e) {
    return e.what();
  } catch (const UsageError& e) {
    return std::string("usage: ") + e.what();
  }
  return "no error";
}

const char* kMinimal = R"({"mesh": {"path": "m.obj"}})";

}  // namespace

TEST(Scene, DefaultsAndRelativePaths) {
  const SceneDesc s = parse_scene_text(kMinimal, "scene.json", "/base");
  EXPECT_EQ(s.mesh.path, fs::path("/base/m.obj"));
  EXPECT_EQ(s.sampling.count, 10230);
  EXPECT_EQ(s.sampling.method, SamplingMethod::BlueNoise);
  ASSERT_EQ(s.pattern.thresholds.size(), 3u);
  EXPECT_FLOAT_EQ(s.pattern.thresholds[1], 0.5f);
  EXPECT_FLOAT_EQ(s.micropolygons.size, 0.04f);
  EXPECT_EQ(s.composite, CompositeMode::PerPixel);
  EXPECT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.mesh.crease_deg, 60.0f);
}

TEST(Scene, MeshCreaseAngle) {
  // The scene's default is the loaders' own.
  EXPECT_EQ(SceneDesc().mesh.crease_deg, MeshOptions().crease_deg);
  EXPECT_EQ(parse_scene_text(R"({"mesh": {"path": "m.obj", "crease_deg": 30}})", "scene.json", "/base")
                .mesh.crease_deg,
            30.0f);
  EXPECT_EQ(parse_scene_text(kMinimal, "scene.json", "/base", {"mesh.crease_deg=180"}).mesh.crease_deg,
            180.0f);
  EXPECT_EQ(error_of(R"({"mesh": {"path": "m.obj", "crease_deg": 200}})"),
            "scene.json: mesh.crease_deg: expected a number in [0, 180], got 200");
  EXPECT_EQ(error_of(R"({"mesh": {"path": "m.obj", "crease_deg": "sharp"}})"),
            "scene.json: mesh.crease_deg: expected a number in [0, 180], got \"sharp\"");
}

// pattern.mip_sharpen: the strand rule's limit in levels, 0 (the footprint's level) to 3.
TEST(Scene, MipSharpenKey) {
  EXPECT_EQ(parse_scene_text(kMinimal, "scene.json", "/base").pattern.mip_sharpen, PatternDesc{}.mip_sharpen);
  EXPECT_EQ(
      parse_scene_text(kMinimal, "scene.json", "/base", {"pattern.mip_sharpen=0.5"}).pattern.mip_sharpen,
      0.5f);
  EXPECT_EQ(error_of(kMinimal, {"pattern.mip_sharpen=4"}),
            "scene.json: pattern.mip_sharpen (from --set): expected a number in [0, 3], got 4");
}

// pattern.local_mean: the local mean's block as a fraction of the micropolygon height, 0 (off) to 4.
TEST(Scene, LocalMeanKey) {
  EXPECT_EQ(parse_scene_text(kMinimal, "scene.json", "/base").pattern.local_mean, 0.25f);
  EXPECT_EQ(parse_scene_text(kMinimal, "scene.json", "/base", {"pattern.local_mean=0"}).pattern.local_mean,
            0.0f);
  EXPECT_EQ(error_of(kMinimal, {"pattern.local_mean=-1"}),
            "scene.json: pattern.local_mean (from --set): expected a number in [0, 4], got -1");
}

// The look keys of issue 19: their defaults (the root anchor, no inset, culling 30 degrees past
// the silhouette, the unit as a mean-1 modulation) and their values.
TEST(Scene, AnchoringCullingAndUnitNormalizeKeys) {
  const SceneDesc d = parse_scene_text(kMinimal, "scene.json", "/base");
  EXPECT_EQ(d.micropolygons.anchor, Anchor::Base);
  EXPECT_EQ(d.micropolygons.prepass_inset, 0.0f);
  EXPECT_EQ(d.micropolygons.cull_margin_deg, 30.0f);
  EXPECT_EQ(d.unit.normalize, UnitNormalize::Auto);
  EXPECT_EQ(d.btf.below_horizon_deg, 20.0f);
  EXPECT_EQ(d.pattern.threshold_jitter, 0.3f);
  EXPECT_TRUE(d.btf.curved_horizon);
  EXPECT_TRUE(d.bounce.enabled);
  EXPECT_EQ(d.bounce.emitters, 4096);
  const SceneDesc off =
      parse_scene_text(kMinimal, "scene.json", "/base",
                       {"bounce.enabled=false", "bounce.emitters=64", "btf.curved_horizon=false"});
  EXPECT_FALSE(off.bounce.enabled);
  EXPECT_EQ(off.bounce.emitters, 64);
  EXPECT_FALSE(off.btf.curved_horizon);
  EXPECT_EQ(error_of(kMinimal, {"bounce.emitters=0"}),
            "scene.json: bounce.emitters (from --set): expected an integer in [1, 1048576], got 0");
  EXPECT_EQ(error_of(kMinimal, {"pattern.threshold_jitter=0.7"}),
            "scene.json: pattern.threshold_jitter (from --set): expected a number in [0, 0.5], got 0.7");
  EXPECT_EQ(
      parse_scene_text(kMinimal, "scene.json", "/base", {"btf.below_horizon_deg=0"}).btf.below_horizon_deg,
      0.0f);
  const SceneDesc s = parse_scene_text(
      kMinimal, "scene.json", "/base",
      {"micropolygons.cull_margin_deg=0", "unit.normalize=none", "micropolygons.anchor=center"});
  EXPECT_EQ(s.micropolygons.cull_margin_deg, 0.0f);
  EXPECT_EQ(s.unit.normalize, UnitNormalize::None);
  EXPECT_EQ(s.micropolygons.anchor, Anchor::Center);
  EXPECT_EQ(error_of(kMinimal, {"unit.normalize=mean"}),
            "scene.json: unit.normalize (from --set): expected one of auto, view, none, got \"mean\"");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "micropolygons": {"cull_margin_deg": 100}})"),
            "scene.json: micropolygons.cull_margin_deg: expected a number in [0, 90], got 100");
}

TEST(Scene, MeshShorthandAndNestedValues) {
  const SceneDesc s = parse_scene_text(R"({"mesh": "../m.obj", "tilt": {"mode": "toward", "point": [1,2,3],
      "elevation_deg": 30}, "image": {"background": "transparent"}, "composite": "per_image",
      "lights": [{"type": "point", "position": [0, 5, 0]}, {"direction": [0, 0, 2]}]})",
                                       "scene.json", "/base/sub");
  EXPECT_EQ(s.mesh.path, fs::path("/base/m.obj"));
  EXPECT_EQ(s.tilt.mode, TiltMode::Toward);
  ASSERT_TRUE(s.tilt.point.has_value());
  EXPECT_FLOAT_EQ(s.tilt.point->y, 2.0f);
  EXPECT_EQ(s.image.background.w, 0.0f);
  EXPECT_EQ(s.composite, CompositeMode::PerImage);
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].type, LightType::Point);
  EXPECT_FLOAT_EQ(s.lights[1].direction.z, 1.0f);  // normalised
}

TEST(Scene, ErrorsNameFileAndKeyPath) {
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "sampling": {"count": -3}})"),
            "scene.json: sampling.count: expected a positive integer, got -3");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "sampling": {"count": 2.5}})"),
            "scene.json: sampling.count: expected a positive integer, got 2.5");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "sampling": {"cuont": 3}})"),
            "scene.json: sampling.cuont: unknown key (did you mean 'count'?)");
  EXPECT_EQ(
      error_of(R"({"mesh": "m.obj", "tilt": {"mode": "sideways"}})"),
      "scene.json: tilt.mode: expected one of normal, direction, toward, away, vertex, got \"sideways\"");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "tilt": {"elevation_deg": 120}})"),
            "scene.json: tilt.elevation_deg: expected a number in [0, 90], got 120");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "camera": {"eye": [1, 2]}})"),
            "scene.json: camera.eye: expected an array of 3 numbers, got [1,2]");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "camera": "front"})"),
            "scene.json: camera: expected an object, got \"front\"");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "lights": [{"type": "area"}]})"),
            "scene.json: lights.0.type: expected one of directional, point, environment, got \"area\"");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "pattern": {"thresholds": []}})"),
            "scene.json: pattern.thresholds: expected an array of at least 1 number in [0.001, 1], got []");
  EXPECT_EQ(error_of(R"({"sampling": {}})"),
            "scene.json: mesh: expected a mesh (\"mesh\": {\"path\": ...}), got nothing");
  EXPECT_EQ(error_of("[1, 2]"), "scene.json: expected a JSON object at the top level, got [1,2]");
  EXPECT_NE(error_of("{\"mesh\": \n\"m.obj\",}").find("scene.json: invalid JSON: parse error at line 2"),
            std::string::npos)
      << error_of("{\"mesh\": \n\"m.obj\",}");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "exposure": 1e999})").rfind("scene.json: invalid JSON: ", 0), 0u);
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "image": {"width": 0}})"),
            "scene.json: image.width: expected an integer in [1, 16384], got 0");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "tilt": {"direction": [0, 0, 0]}})"),
            "scene.json: tilt.direction: expected a non-zero direction, got [0,0,0]");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "btf": {"shading_rate": 3}})"),
            "scene.json: btf.shading_rate: expected 1, 2, 4 or 8, got 3");
}

TEST(Scene, SetOverridesAnyKey) {
  const SceneDesc s = parse_scene_text(R"({"mesh": "m.obj", "lights": [{}]})", "scene.json", "/base",
                                       {"sampling.count=100000", "tilt.mode=away", "camera.eye=[0,0,5]",
                                        "unit.path=u", "lights.0.color=[2,2,2]"});
  EXPECT_EQ(s.sampling.count, 100000);
  EXPECT_EQ(s.tilt.mode, TiltMode::Away);
  ASSERT_TRUE(s.camera.eye.has_value());
  EXPECT_FLOAT_EQ(s.camera.eye->z, 5.0f);
  EXPECT_EQ(s.unit.path, fs::current_path() / "u");
  EXPECT_FLOAT_EQ(s.lights[0].color.x, 2.0f);  // --set paths are relative to the working folder
  EXPECT_EQ(error_of(kMinimal, {"sampling.count=-3"}),
            "scene.json: sampling.count (from --set): expected a positive integer, got -3");
  EXPECT_EQ(error_of(kMinimal, {"sampling.bogus=1"}),
            "scene.json: sampling.bogus (from --set): unknown key (known keys: count, method, seed)");
  EXPECT_EQ(error_of(kMinimal, {"camera.fov=30"}),
            "scene.json: camera.fov (from --set): unknown key (did you mean 'fov_deg'?)");
  EXPECT_EQ(error_of(kMinimal, {"novalue"}), "usage: --set expects key.path=value, got 'novalue'");
}

TEST(Scene, FileErrors) {
  testing::TempDir tmp;
  try {
    parse_scene(tmp / "missing.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (tmp / "missing.json").string() + ": no such file");
  }
  fs::create_directories(tmp / "d.json");
  EXPECT_THROW(parse_scene(tmp / "d.json"), InputError);
}

TEST(Scene, BundledExamplesParse) {
  for (const auto& e : fs::directory_iterator(fs::path(PELT_SOURCE_DIR) / "examples")) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    const SceneDesc s = parse_scene(e.path());
    EXPECT_TRUE(fs::exists(s.mesh.path)) << s.mesh.path;
    if (!s.unit.path.empty()) {
      EXPECT_TRUE(fs::exists(s.unit.path / "unit.json")) << s.unit.path;
    }
    if (!s.btf.path.empty()) {
      EXPECT_TRUE(fs::exists(s.btf.path)) << s.btf.path;
    }
  }
}

}  // namespace pelt

namespace pelt {

TEST(Scene, EnvironmentEntries) {
  const SceneDesc d = parse_scene_text(R"({"mesh": "m.obj", "lights": [
      {"type": "directional", "direction": [0, 1, 0]},
      {"type": "environment", "color": [0.08, 0.08, 0.08]},
      {"type": "environment", "zenith": [0.1, 0.2, 0.6], "horizon": [0.7, 0.7, 0.8], "intensity": 0.5},
      {"type": "environment", "zenith": [0.1, 0.2, 0.6], "ground": [0.1, 0.1, 0.05]},
      {"type": "environment", "image": "sky.hdr", "rotation_deg": -30, "intensity": 2}]})",
                                       "scene.json", "/base");
  ASSERT_EQ(d.lights.size(), 5u);
  EXPECT_EQ(d.lights[1].type, LightType::Environment);
  EXPECT_EQ(d.lights[1].environment, EnvironmentKind::Constant);
  EXPECT_FLOAT_EQ(d.lights[1].color.y, 0.08f);
  EXPECT_EQ(d.lights[2].environment, EnvironmentKind::Sky);
  EXPECT_FLOAT_EQ(d.lights[2].zenith.z, 0.6f);
  EXPECT_FLOAT_EQ(d.lights[2].ground.x, 0.7f);  // the horizon's, unless given
  EXPECT_FLOAT_EQ(d.lights[2].intensity, 0.5f);
  EXPECT_FLOAT_EQ(d.lights[3].horizon.x, 1.0f);
  EXPECT_FLOAT_EQ(d.lights[3].ground.z, 0.05f);
  EXPECT_EQ(d.lights[4].environment, EnvironmentKind::Image);
  EXPECT_EQ(d.lights[4].image, fs::path("/base/sky.hdr"));
  EXPECT_FLOAT_EQ(d.lights[4].rotation_deg, -30.0f);
  EXPECT_EQ(make_lights(d.lights).size(), 1u);  // environments are not lights
  const std::string head = R"({"mesh": "m.obj", "lights": [{"type": "environment", )";
  EXPECT_EQ(error_of(head + R"("image": "a.hdr", "horizon": [1, 1, 1]}]})"),
            "scene.json: lights.0.image: expected no image beside a sky's zenith, horizon or ground (one or "
            "the other), got \"a.hdr\"");
  EXPECT_EQ(
      error_of(head + R"("image": "a.hdr", "color": [1, 1, 1]}]})"),
      "scene.json: lights.0.color: expected no color beside an image (intensity scales it), got [1,1,1]");
  EXPECT_EQ(error_of(head + R"("zenith": [1, -1, 1]}]})"),
            "scene.json: lights.0.zenith: expected non-negative RGB, got [1,-1,1]");
  EXPECT_EQ(error_of(head + R"("intensity": -1}]})"),
            "scene.json: lights.0.intensity: expected a number in [0, 1e+06], got -1");
  EXPECT_EQ(error_of(head + R"("position": [0, 1, 0]}]})"),
            "scene.json: lights.0.position: unknown key (known keys: color, intensity, rotation_deg, type)");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "lights": [{"type": "directional", "zenith": [1, 1, 1]}]})"),
            "scene.json: lights.0.zenith: unknown key (known keys: color, direction, follow_camera, "
            "position, shadow, "
            "type)");
}

}  // namespace pelt
