// Objects, transforms, grooms and maps (scene/object_desc.h, scene/scene_objects.h): the points
// they make, and the errors bad ones give.
#include <pelt/core/error.h>
#include <pelt/io/image_io.h>
#include <pelt/render/micropolygons.h>
#include <pelt/sampling/nearest_surface.h>
#include <pelt/scene/scene.h>
#include <pelt/strands/tfx.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "testing.h"

namespace fs = std::filesystem;
using namespace pelt;

namespace {

std::string data(const std::string& rel) {
  return (pelt::testing::data_dir() / rel).string();
}
std::string groom_file() {
  return (fs::path(PELT_SOURCE_DIR) / "examples/grooms/sphere_groom.tfx").string();
}

// A scene around `body` (the mesh or objects keys), with the fur unit and no BTF.
std::string scene_json(const std::string& body, int count = 4000, const std::string& method = "random") {
  return "{" + body + R"(, "unit": {"path": ")" + data("units/fur") + R"("}, "sampling": {"count": )" +
         std::to_string(count) + R"(, "method": ")" + method + R"("}, "image": {"width": 64, "height": 64}})";
}

Scene scene_of(const std::string& json, const fs::path& dir = "/") {
  return Scene(parse_scene_text(json, "scene.json", dir));
}

std::string error_of(const std::string& json, const fs::path& dir = "/") {
  try {
    scene_of(json, dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A w x h gray map, 0 left of u = split and 1 right of it (written as PNG: 0 and 1 survive the
// sRGB encoding exactly).
void write_split_map(const fs::path& path, float split, int w = 64, int h = 8) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y, 0) = (x + 0.5f) / w > split ? 1.0f : 0.0f;
  write_image(path, img);
}

}  // namespace

TEST(Objects, SingleMeshIsOneObjectAndObjectsParse) {
  const SceneDesc one = parse_scene_text(R"({"mesh": "m.obj"})", "scene.json", "/base");
  ASSERT_EQ(one.objects.size(), 1u);
  EXPECT_EQ(one.objects[0].mesh.path, fs::path("/base/m.obj"));
  EXPECT_EQ(one.objects[0].transform, Mat4(1.0f));
  const SceneDesc two = parse_scene_text(
      R"({"objects": [{"mesh": "a.obj", "transform": {"translate": [1, 2, 3], "scale": 2}},
                      {"mesh": {"path": "b.obj"}, "transform": {"matrix": [1,0,0,5, 0,1,0,6, 0,0,1,7, 0,0,0,1]},
                       "groom": {"strands": "g.tfx", "stride": 3}}]})",
      "scene.json", "/base");
  ASSERT_EQ(two.objects.size(), 2u);
  EXPECT_EQ(two.mesh.path, fs::path("/base/a.obj"));
  EXPECT_EQ(Vec3(two.objects[0].transform * Vec4(1, 1, 1, 1)), Vec3(3, 4, 5));
  EXPECT_EQ(Vec3(two.objects[1].transform * Vec4(0, 0, 0, 1)), Vec3(5, 6, 7));  // row-major
  EXPECT_EQ(two.objects[1].groom.strands, fs::path("/base/g.tfx"));
  EXPECT_EQ(two.objects[1].groom.stride, 3);
  EXPECT_EQ(two.objects[1].key, "objects.1.");
  // Rotations: x, then y, then z.
  const SceneDesc rot =
      parse_scene_text(R"({"mesh": "m.obj", "transform": {"rotate_deg": [0, 0, 90]}})", "scene.json", "/");
  const Vec3 r = Vec3(rot.objects[0].transform * Vec4(1, 0, 0, 1));
  EXPECT_NEAR(r.x, 0.0f, 1e-6f);
  EXPECT_NEAR(r.y, 1.0f, 1e-6f);
}

TEST(Objects, MalformedTransformsNameTheKey) {
  auto err = [](const std::string& json) {
    try {
      parse_scene_text(json, "scene.json", "/");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      err(R"({"mesh": "m.obj", "transform": {"scale": -1}})").find("scene.json: transform.scale: expected"),
      std::string::npos);
  EXPECT_NE(
      err(R"({"mesh": "m.obj", "transform": {"matrix": [1, 2, 3]}})").find("transform.matrix: expected"),
      std::string::npos);
  EXPECT_NE(err(R"({"mesh": "m.obj", "transform": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0,1]}})")
                .find("transform.matrix: expected an affine matrix"),
            std::string::npos);
  EXPECT_NE(err(R"({"mesh": "m.obj", "transform": {"matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})")
                .find("positive determinant"),
            std::string::npos);
  EXPECT_NE(err(R"({"objects": [{"mesh": "m.obj", "transform": {"translat": [1, 0, 0]}}]})")
                .find("objects.0.transform.translat: unknown key"),
            std::string::npos);
  EXPECT_NE(
      err(R"({"mesh": "m.obj", "objects": [{"mesh": "m.obj"}]})").find("no top-level mesh beside objects"),
      std::string::npos);
  EXPECT_NE(err(R"({"objects": []})").find("objects: expected a non-empty array"), std::string::npos);
}

TEST(Objects, TranslatedObjectsPointsMoveExactly) {
  const std::string plane = data("meshes/plane.obj");
  const Scene a = scene_of(scene_json(R"("mesh": ")" + plane + R"(")"));
  const Scene b =
      scene_of(scene_json(R"("mesh": ")" + plane + R"(", "transform": {"translate": [0.5, 0.25, -2]})"));
  ASSERT_EQ(a.points().size(), b.points().size());
  for (size_t i = 0; i < a.points().size(); ++i) {
    ASSERT_EQ(a.points().triangle[i], b.points().triangle[i]) << i;
    const Vec3 d = b.points().position[i] - a.points().position[i];
    ASSERT_NEAR(glm::length(d - Vec3(0.5f, 0.25f, -2)), 0.0f, 1e-5f) << i;
    ASSERT_EQ(a.points().normal[i], b.points().normal[i]) << i;
  }
}

TEST(Objects, TwoObjectsGetPointsByTheirTransformedArea) {
  const std::string plane = data("meshes/plane.obj");
  // The second plane scaled by 2: four times the area, so 4/5 of the points.
  const Scene s = scene_of(scene_json(R"("objects": [{"mesh": ")" + plane + R"("},
      {"mesh": ")" + plane + R"(", "transform": {"scale": 2, "translate": [0, 0, 5]}}])",
                                      10000));
  const size_t tris = s.mesh().triangles.size() / 2;
  size_t second = 0;
  for (uint32_t t : s.points().triangle) second += t >= tris;
  EXPECT_EQ(s.points().size(), 10000u);
  // Random sampling: binomial(10000, 0.8), sd 40; 5 sd.
  EXPECT_NEAR(double(second), 8000.0, 200.0);
  for (size_t i = 0; i < s.points().size(); ++i)
    ASSERT_EQ(s.points().position[i].z > 2.5f, s.points().triangle[i] >= tris) << i;
}

TEST(Objects, GroomRootsBecomePointsAlongTheirStrands) {
  const Scene s = scene_of(scene_json(R"("mesh": ")" + data("meshes/sphere.obj") +
                                      R"(", "groom": {"strands": ")" + groom_file() + R"("})"));
  const StrandSet set = load_tfx(groom_file());
  const SurfacePoints& p = s.points();
  ASSERT_EQ(p.size(), set.strand_count());  // one point a strand, none sampled
  ASSERT_EQ(p.scale.size(), p.size());
  const NearestTriangle nearest(s.mesh(), 0, uint32_t(s.mesh().triangles.size()));
  const float L = s.micropolygons().height;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec3* st = set.strand(i);
    // On the surface, at the root's nearest point.
    EXPECT_LT(nearest.find(p.position[i]).distance, 1e-5f) << i;
    EXPECT_LT(glm::length(p.position[i] - st[0]), 0.02f) << i;
    // Tilted along the root-to-tip chord (it points out of the sphere), sized by the length.
    const Vec3 chord = glm::normalize(st[set.points_per_strand - 1] - st[0]);
    EXPECT_GT(glm::dot(p.tilt[i], chord), 0.99999f) << i;
    EXPECT_NEAR(p.scale[i] * L, float(set.strand_length(i)), 1e-4f) << i;
  }
  // Every second strand with stride 2.
  const Scene half =
      scene_of(scene_json(R"("mesh": ")" + data("meshes/sphere.obj") + R"(", "groom": {"strands": ")" +
                          groom_file() + R"(", "stride": 2})"));
  EXPECT_EQ(half.points().size(), (set.strand_count() + 1) / 2);
  // The camera keeps the longest strands in.
  EXPECT_GT(s.camera_margin(), s.desc().micropolygons.size);
}

TEST(Objects, AGroomAwayFromItsMeshIsAnError) {
  const std::string e = error_of(scene_json(R"("mesh": ")" + data("meshes/sphere.obj") +
                                            R"(", "transform": {"scale": 0.5}, "groom": {"strands": ")" +
                                            groom_file() + R"("})"));
  // Scaled with the mesh, the groom still fits; moved away from it alone it would not: the
  // groom is in the mesh's coordinates, so scaling both keeps it on.
  EXPECT_EQ(e, "no error");
  const std::string far = error_of(scene_json(R"("mesh": ")" + data("meshes/plane.obj") +
                                              R"(", "groom": {"strands": ")" + groom_file() + R"("})"));
  EXPECT_NE(far.find("sphere_groom.tfx: a strand's root"), std::string::npos) << far;
  EXPECT_NE(far.find("groom.max_distance"), std::string::npos) << far;
}

TEST(Objects, HalfBlackDensityMapHalvesThePoints) {
  pelt::testing::TempDir dir;
  write_split_map(dir / "half.png", 0.5f);
  const std::string plane = data("meshes/plane.obj");
  const Scene s = scene_of(
      scene_json(R"("mesh": ")" + plane + R"(", "maps": {"density": "half.png"})", 20000, "blue_noise"),
      dir.path());
  size_t left = 0, right = 0;
  for (const Vec2& uv : s.points().uv) {
    // Bilinear and repeated: the map is 0 from the first black texel's centre to the last's.
    left += uv.x > 0.01f && uv.x < 0.49f;
    right += uv.x > 0.51f;
  }
  EXPECT_EQ(left, 0u);
  // Of 20000 points, the white half's ~10000 kept, the black half's dropped: within 3% (the
  // bands between texel centres at the split and at the wrap are kept with a probability in
  // between: about 1/128 of the width each, ~80 points).
  EXPECT_NEAR(double(s.points().size()), 10000.0 + 80.0, 300.0);
  EXPECT_GT(right, 9700u);
}

TEST(Objects, LengthTiltAndColourMaps) {
  pelt::testing::TempDir dir;
  write_split_map(dir / "white.png", -1.0f, 4, 4);
  // Tangent-space RGB (1, 0.5, 0.5): along the surface's u, flat (plane.obj: u runs along +x,
  // the normal is +y). 0.2158 linear is sRGB 128, which the data map reads as 128/255.
  Image tilt(4, 4, 3, 0.2158f);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) tilt.at(x, y, 0) = 1;
  write_image(dir / "tilt.png", tilt);
  const std::string plane = data("meshes/plane.obj");
  const Scene s =
      scene_of(scene_json(R"("mesh": ")" + plane +
                          R"(", "maps": {"length": "white.png", "length_max": 2.5, "color": "white.png"})"),
               dir.path());
  ASSERT_EQ(s.points().scale.size(), s.points().size());
  for (float sc : s.points().scale) ASSERT_NEAR(sc, 2.5f, 1e-5f);
  ASSERT_EQ(s.points().tint.size(), s.points().size());  // a white colour map: tints of 1
  for (const Vec3& c : s.points().tint) ASSERT_NEAR(glm::length(c - Vec3(1)), 0.0f, 1e-5f);
  const Scene t =
      scene_of(scene_json(R"("mesh": ")" + plane + R"(", "maps": {"tilt": "tilt.png"})"), dir.path());
  for (const Vec3& d : t.points().tilt) ASSERT_GT(glm::dot(d, Vec3(1, 0, 0)), 0.9999f);
  // The micropolygons of a scaled point are 2.5 times as large.
  const Camera cam = s.camera();
  struct First : ViewSelector {
    ImageChoice select(const Vec3&, const Vec3&, const Vec3&) const override { return {}; }
  } sel;
  std::vector<Micropolygon> one, scaled;
  const SurfacePoints& p = s.points();
  build_micropolygons(p.position.data(), p.normal.data(), p.tilt.data(), 1, cam, s.micropolygons(), sel, one);
  build_micropolygons(p.position.data(), p.normal.data(), p.tilt.data(), 1, cam, s.micropolygons(), sel,
                      scaled, p.scale.data());
  ASSERT_EQ(one.size(), 1u);
  ASSERT_EQ(scaled.size(), 1u);
  EXPECT_NEAR(glm::length(scaled[0].corner[3] - scaled[0].corner[0]),
              2.5f * glm::length(one[0].corner[3] - one[0].corner[0]), 1e-5f);
  EXPECT_NEAR(glm::length(scaled[0].corner[1] - scaled[0].corner[0]),
              2.5f * glm::length(one[0].corner[1] - one[0].corner[0]), 1e-5f);
}

TEST(Objects, BadMapsExitTwoNamingTheKey) {
  pelt::testing::TempDir dir;
  auto render = [&](const std::string& body) {
    pelt::testing::write_text(dir / "scene.json", scene_json(body));
    return pelt::testing::run_pelt("render -q " + pelt::testing::shell_quote((dir / "scene.json").string()) +
                                   " -o " + pelt::testing::shell_quote((dir / "out.png").string()));
  };
  const std::string spot = data("meshes/spot_uv.obj"), bunny = data("meshes/bunny.obj");
  pelt::testing::RunResult r = render(R"("mesh": ")" + spot + R"(", "maps": {"density": "missing.png"})");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(maps.density in "), std::string::npos) << r.err;
  pelt::testing::write_text(dir / "bad.png", "not a png");
  r = render(R"("objects": [{"mesh": ")" + spot + R"(", "maps": {"color": "bad.png"}}])");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.png"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(objects.0.maps.color in "), std::string::npos) << r.err;
  r = render(R"("mesh": ")" + bunny + R"(", "maps": {"length": "bad.png"})");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("scene.json: maps need a mesh with UVs (" + bunny + " has none)"), std::string::npos)
      << r.err;
  r = render(R"("mesh": ")" + bunny + R"(", "transform": {"rotate_deg": [1, 2]})");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("transform.rotate_deg: expected"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}
