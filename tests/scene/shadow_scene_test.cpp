// Shadows through the scene: the keys, the cache of maps in the built scene, and what they do
// to the picture (off: exactly the picture without maps; on: darker where the body hides the
// light, never brighter).
#include <pelt/core/error.h>
#include <pelt/render/fur_shadow.h>
#include <pelt/render/shadow_map.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include "testing.h"

namespace pelt {
namespace {

SceneDesc scene_desc(std::vector<std::string> sets = {}) {
  for (const char* s : {"image.width=160", "image.height=160", "sampling.count=3000"}) sets.push_back(s);
  return parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json", sets);
}

std::string error_of(const std::string& text) {
  try {
    parse_scene_text(text, "scene.json", ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Image render(const SceneDesc& d) {
  const Scene scene(d);
  CpuRenderer r(scene);
  return r.render(scene.camera()).final;
}

}  // namespace

TEST(Shadows, KeysDefaultsAndErrors) {
  const SceneDesc d = parse_scene_text(R"({"mesh": "m.obj"})", "scene.json", ".");
  EXPECT_TRUE(d.shadows.enabled);
  EXPECT_EQ(d.shadows.map_size, 2048);
  EXPECT_TRUE(d.lights.at(0).shadow);
  const SceneDesc e = parse_scene_text(
      R"({"mesh": "m.obj", "lights": [{"type": "point", "shadow": false}],
          "shadows": {"enabled": false, "map_size": 512, "filter_texels": 0, "bias": 2, "normal_offset": 0.5}})",
      "scene.json", ".");
  EXPECT_FALSE(e.lights.at(0).shadow);
  EXPECT_FALSE(e.shadows.enabled);
  EXPECT_EQ(e.shadows.map_size, 512);
  EXPECT_EQ(e.shadows.filter_texels, 0.0f);
  EXPECT_EQ(e.shadows.bias, 2.0f);
  EXPECT_EQ(e.shadows.normal_offset, 0.5f);
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "shadows": {"map_size": 8}})"),
            "scene.json: shadows.map_size: expected an integer in [16, 8192], got 8");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "shadows": {"enabled": 1}})"),
            "scene.json: shadows.enabled: expected true or false, got 1");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "shadows": {"filter_texels": 9}})"),
            "scene.json: shadows.filter_texels: expected a number in [0, 8], got 9");
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "shadows": {"size": 9}})")
                .rfind("scene.json: shadows.size: unknown key", 0),
            0u);
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "lights": [{"shadow": "yes"}]})"),
            "scene.json: lights.0.shadow: expected true or false, got \"yes\"");
}

// Off is the picture without maps: the same as every light saying "shadow": false, bit for bit;
// on, a light from behind and below darkens the body (shadowed pixels) and brightens nothing.
TEST(Shadows, OffIsThePictureWithoutMapsAndOnOnlyDarkens) {
  // Shaded per pixel: the lattice shades shadow edges finer, which can move a pixel either way.
  const std::vector<std::string> light = {"lights.0.direction=[0.8,-0.2,-0.55]", "btf.shading_rate=1"};
  auto with = [&](std::vector<std::string> s) {
    s.insert(s.end(), light.begin(), light.end());
    return scene_desc(s);
  };
  const Image off = render(with({"shadows.enabled=false"}));
  const Image no_light_shadow = render(with({"lights.0.shadow=false"}));
  ASSERT_EQ(off.data(), no_light_shadow.data());
  const Image on = render(with({}));
  ASSERT_EQ(on.width(), off.width());
  size_t darker = 0;
  for (size_t i = 0; i < on.data().size(); i += 4) {
    for (int c = 0; c < 3; ++c) EXPECT_LE(on.data()[i + c], off.data()[i + c] + 1e-4f) << "pixel " << i / 4;
    darker += on.data()[i] < off.data()[i] - 0.01f;
  }
  EXPECT_GT(darker, 50u);
}

// The maps live in the built scene: a camera move or a size change keeps them, the same light
// keeps its map, a moved light gets a new one, and turning shadows off and on rebuilds nothing.
// The fur's lift is a derived value: half the micropolygon height where a unit is drawn, and it
// follows the size as the viewer's slider moves it; a bare body is its own receiver.
TEST(Shadows, FurLiftFollowsTheMicropolygonSize) {
  Scene scene(scene_desc());
  auto lift = [&] {
    for (const Light& l : scene.lights())
      if (l.shadow) return l.shadow->params().lift;
    return -1.0f;
  };
  const float length = scene.bounds().length();
  EXPECT_FLOAT_EQ(lift(), 0.5f * scene.desc().micropolygons.size * length);
  scene.set_micropolygon_size(2 * scene.desc().micropolygons.size);
  EXPECT_FLOAT_EQ(lift(), 0.5f * scene.desc().micropolygons.size * length);
  const Scene bare(
      parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "tools/reference/scenes/bunny_fur_bare.json",
                  {"image.width=64", "image.height=64"}));
  for (const Light& l : bare.lights()) {
    if (l.shadow) {
      EXPECT_EQ(l.shadow->params().lift, 0.0f);
    }
  }
  const SceneDesc d =
      parse_scene_text(R"({"mesh": "m.obj", "shadows": {"fur_lift": 0.25}})", "scene.json", ".");
  EXPECT_EQ(d.shadows.fur_lift, 0.25f);
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "shadows": {"fur_lift": 3}})"),
            "scene.json: shadows.fur_lift: expected a number in [0, 2], got 3");
}

TEST(Shadows, MapsAreBuiltOncePerLight) {
  Scene scene(scene_desc({"shadows.map_size=256"}));
  ASSERT_EQ(scene.lights().size(), 1u);
  const ShadowMap* map = scene.lights()[0].shadow;
  ASSERT_NE(map, nullptr);
  EXPECT_GT(scene.shadow_build_ms(), 0.0);
  scene.set_micropolygon_size(0.05f);
  EXPECT_EQ(scene.lights()[0].shadow, map);
  std::vector<LightDesc> lights = scene.desc().lights;
  scene.set_lights(lights);
  EXPECT_EQ(scene.lights()[0].shadow, map);
  EXPECT_EQ(scene.shadow_build_ms(), 0.0);
  scene.set_shadows_enabled(false);
  EXPECT_EQ(scene.lights()[0].shadow, nullptr);
  scene.set_shadows_enabled(true);
  EXPECT_EQ(scene.lights()[0].shadow, map);
  EXPECT_EQ(scene.shadow_build_ms(), 0.0);
  lights[0].direction = glm::normalize(Vec3(-0.3f, 0.6f, 0.75f));
  scene.set_lights(lights);
  ASSERT_NE(scene.lights()[0].shadow, nullptr);
  EXPECT_TRUE(scene.lights()[0].shadow->made_for(scene.lights()[0]));
  EXPECT_FALSE(map->made_for(scene.lights()[0]));
}

// The fur's deep opacity maps (render/fur_shadow.h) in the scene: made for each shadowing light
// where a unit grows, over the light's shadow map, sized from the micropolygon height and made
// again when the size or the points change; "shadows.fur": false and set_fur_shadows(false) give
// the same picture, and with the key light from behind the fur only darkens, somewhere.
TEST(Shadows, FurOpacityMapsFollowTheFur) {
  Scene scene(scene_desc({"shadows.map_size=256"}));
  const ShadowMap* map = scene.lights().at(0).shadow;
  ASSERT_NE(map, nullptr);
  ASSERT_NE(map->fur(), nullptr);
  const float height = scene.micropolygons().height;
  EXPECT_FLOAT_EQ(map->fur()->height(), height);
  // A directional light's map spans the bounding sphere: 161 texels for the bunny at 0.04.
  EXPECT_EQ(map->fur()->size(), fur_map_size(2 * scene.bounds().radius(), height));
  EXPECT_EQ(map->fur()->size(), 161);
  const uint64_t rev = map->fur_revision();
  scene.set_micropolygon_size(0.05f);
  EXPECT_EQ(scene.lights().at(0).shadow, map);  // the body's map stays
  EXPECT_NE(map->fur_revision(), rev);
  EXPECT_FLOAT_EQ(map->fur()->height(), scene.micropolygons().height);
  EXPECT_EQ(map->fur()->size(), fur_map_size(2 * scene.bounds().radius(), scene.micropolygons().height));
  EXPECT_LT(map->fur()->size(), 161);  // a taller fur, coarser texels
  scene.set_fur_shadows(false);
  EXPECT_EQ(map->fur(), nullptr);
  scene.set_fur_shadows(true);
  EXPECT_NE(map->fur(), nullptr);
  // A bare body has none.
  const Scene bare(
      parse_scene(std::filesystem::path(PELT_SOURCE_DIR) / "tools/reference/scenes/bunny_fur_bare.json",
                  {"image.width=64", "image.height=64"}));
  for (const Light& l : bare.lights()) {
    if (l.shadow) {
      EXPECT_EQ(l.shadow->fur(), nullptr);
    }
  }
  const SceneDesc d = parse_scene_text(R"({"mesh": "m.obj", "shadows": {"fur": false}})", "scene.json", ".");
  EXPECT_FALSE(d.shadows.fur);
  EXPECT_TRUE(parse_scene_text(R"({"mesh": "m.obj"})", "scene.json", ".").shadows.fur);
  EXPECT_EQ(error_of(R"({"mesh": "m.obj", "shadows": {"fur": "no"}})"),
            "scene.json: shadows.fur: expected true or false, got \"no\"");
}

TEST(Shadows, FurShadowsOffIsTheSettingAndOnOnlyDarkens) {
  const std::vector<std::string> light = {"lights.0.direction=[0.8,-0.2,-0.55]", "btf.shading_rate=1",
                                          "bounce.enabled=false"};
  auto with = [&](std::vector<std::string> s) {
    s.insert(s.end(), light.begin(), light.end());
    return scene_desc(s);
  };
  const Image off = render(with({"shadows.fur=false"}));
  Scene switched(with({}));
  switched.set_fur_shadows(false);
  CpuRenderer r(switched);
  ASSERT_EQ(r.render(switched.camera()).final.data(), off.data());
  const Image on = render(with({}));
  size_t darker = 0;
  for (size_t i = 0; i < on.data().size(); i += 4) {
    for (int c = 0; c < 3; ++c) EXPECT_LE(on.data()[i + c], off.data()[i + c] + 1e-4f) << "pixel " << i / 4;
    darker += on.data()[i] < off.data()[i] - 0.01f;
  }
  EXPECT_GT(darker, 20u);
}

}  // namespace pelt
