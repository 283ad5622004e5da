// End-to-end tests of `pelt sample`.
#include <pelt/io/image_io.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <cmath>
#include <cstring>

namespace pelt {
namespace {

using testing::run_pelt;

std::string quoted(const std::filesystem::path& p) {
  return pelt::testing::shell_quote(p.string());
}

// A scene on the small bunny; `extra` adds keys inside the top-level object.
std::filesystem::path write_scene(const testing::TempDir& tmp, const std::string& extra = "") {
  const auto path = tmp / "scene.json";
  testing::write_text(path, "{\"mesh\": \"" + (testing::data_dir() / "meshes/bunny.obj").string() +
                                "\", \"sampling\": {\"count\": 500}, \"tilt\": {\"mode\": \"toward\", "
                                "\"elevation_deg\": 30, \"jitter_deg\": 5}" +
                                extra + "}");
  return path;
}

TEST(CliSample, WritesBinaryPlyAndPrintsASummary) {
  testing::TempDir tmp;
  const auto scene = write_scene(tmp);
  const auto r = run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "p.ply") + " -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("sampled 500 points (blue_noise, seed 1) on bunny.obj (6598 triangles)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("tilt toward, elevation 30 deg, jitter 5 deg"), std::string::npos) << r.out;
  const std::string ply = testing::read_text(tmp / "p.ply");
  const size_t end = ply.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  EXPECT_EQ(ply.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(ply.find("element vertex 500\n"), std::string::npos);
  EXPECT_EQ(ply.size(), end + 11 + 500 * 36);
  // Every tilt is unit length and above the surface's side of its normal.
  for (size_t i = 0; i < 500; ++i) {
    float rec[9];
    std::memcpy(rec, ply.data() + end + 11 + i * 36, 36);
    const float len = std::sqrt(rec[6] * rec[6] + rec[7] * rec[7] + rec[8] * rec[8]);
    EXPECT_NEAR(len, 1.0f, 1e-5f);
    EXPECT_GT(rec[3] * rec[6] + rec[4] * rec[7] + rec[5] * rec[8], 0.0f);
  }
}

// The points a render makes: every object, transformed. Two unit cubes' worth of bunny, the second
// moved 10 along x: points on both, by area; an output over one of the scene's inputs (the second
// mesh) is refused.
TEST(CliSample, EveryObjectOfTheSceneIsSampled) {
  testing::TempDir tmp;
  const std::string mesh = (testing::data_dir() / "meshes/bunny.obj").string();
  const auto scene = tmp / "two.json";
  std::filesystem::copy_file(mesh, tmp / "second.obj");
  testing::write_text(scene,
                      "{\"objects\": [{\"mesh\": \"" + mesh +
                          "\"}, {\"mesh\": \"second.obj\", "
                          "\"transform\": {\"translate\": [10, 0, 0]}}], \"sampling\": {\"count\": 400}}");
  const auto r = run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "p.ply") + " -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("on bunny.obj and 1 more (13196 triangles)"), std::string::npos) << r.out;
  const std::string ply = testing::read_text(tmp / "p.ply");
  const size_t end = ply.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  ASSERT_EQ(ply.size(), end + 11 + 400 * 36);
  int moved = 0;
  for (size_t i = 0; i < 400; ++i) {
    float x = 0;
    std::memcpy(&x, ply.data() + end + 11 + i * 36, 4);
    moved += x > 5.0f;
  }
  EXPECT_GT(moved, 150);  // half each, by area
  EXPECT_LT(moved, 250);
  // A second object's mesh is an input too: -o over it is refused and the file kept.
  std::filesystem::copy_file(testing::test_data_dir() / "tilt_grid.ply", tmp / "grid.ply");
  const auto scene2 = tmp / "grid.json";
  testing::write_text(scene2, "{\"objects\": [{\"mesh\": \"" + mesh + "\"}, {\"mesh\": \"grid.ply\"}]}");
  const std::string before = testing::read_text(tmp / "grid.ply");
  const auto over = run_pelt("sample " + quoted(scene2) + " -o " + quoted(tmp / "grid.ply") + " -q");
  EXPECT_EQ(over.status, 2) << over.err;
  EXPECT_NE(over.err.find("input"), std::string::npos) << over.err;
  EXPECT_EQ(testing::read_text(tmp / "grid.ply"), before);
}

TEST(CliSample, SetOverridesAsciiAndThreadsGiveTheSameFile) {
  testing::TempDir tmp;
  const auto scene = write_scene(tmp);
  auto r = run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "a.ply") +
                    " --set sampling.count=321 --set sampling.method=random --ascii --threads 1 -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("sampled 321 points (random"), std::string::npos) << r.out;
  EXPECT_EQ(testing::read_text(tmp / "a.ply").rfind("ply\nformat ascii 1.0\n", 0), 0u);
  r = run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "b.ply") +
               " --set sampling.count=321 --set sampling.method=random --ascii --threads 2 -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(testing::read_text(tmp / "a.ply"), testing::read_text(tmp / "b.ply"));
}

TEST(CliSample, StatsAndComparePreview) {
  testing::TempDir tmp;
  const auto scene = write_scene(tmp);
  const auto r =
      run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "p.ply") + " --stats --compare --preview " +
               quoted(tmp / "v.png") + " --preview-size 64 --preview-tilts 0.05 -q");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("blue_noise nearest-neighbour distance: min"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("random nearest-neighbour distance: min"), std::string::npos) << r.out;
  const Image img = read_image(tmp / "v.png");
  EXPECT_EQ(img.width(), 64 + 8 + 64);
  EXPECT_EQ(img.height(), 64);
  // Something was drawn: not all white.
  float darkest = 1;
  for (float v : img.data()) darkest = std::min(darkest, v);
  EXPECT_LT(darkest, 0.5f);
}

TEST(CliSample, BadInputIsExitTwo) {
  testing::TempDir tmp;
  const auto scene = write_scene(tmp);
  // vertex mode on a mesh without per-vertex tilts names the mesh
  auto r = run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "p.ply") + " --set tilt.mode=vertex");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bunny.obj: tilt.mode is \"vertex\" but the mesh has no per-vertex tilt"),
            std::string::npos)
      << r.err;
  // a bad scene value names the key
  r = run_pelt("sample " + quoted(scene) + " -o " + quoted(tmp / "p.ply") + " --set sampling.count=-3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("sampling.count"), std::string::npos) << r.err;
  // never over an input
  r = run_pelt("sample " + quoted(scene) + " -o " + quoted(scene));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("refusing to write an output over an input file"), std::string::npos) << r.err;
  // missing -o
  r = run_pelt("sample " + quoted(scene));
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(std::filesystem::exists(tmp / "p.ply"));
}

// tilt.mode vertex on a PLY with per-vertex tx ty tz: a unit square in z = 0 whose vertices all
// tilt along +x gives tilts (cos 30°, 0, sin 30°) everywhere.
TEST(CliSample, VertexTiltsFromAPly) {
  testing::TempDir tmp;
  testing::write_text(tmp / "quad.ply",
                      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                      "property float z\nproperty float tx\nproperty float ty\nproperty float tz\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                      "0 0 0 1 0 0\n1 0 0 2 0 0\n1 1 0 1 0 0.5\n0 1 0 1 0 -0.5\n4 0 1 2 3\n");
  testing::write_text(tmp / "scene.json",
                      "{\"mesh\": \"quad.ply\", \"sampling\": {\"count\": 64}, "
                      "\"tilt\": {\"mode\": \"vertex\", \"elevation_deg\": 30}}");
  const auto r = run_pelt("sample " + quoted(tmp / "scene.json") + " -o " + quoted(tmp / "p.ply") + " -q");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string ply = testing::read_text(tmp / "p.ply");
  const size_t body = ply.find("end_header\n") + 11;
  ASSERT_EQ(ply.size(), body + 64 * 36);
  const float c = std::cos(30.0f * 3.14159265f / 180.0f), s = std::sin(30.0f * 3.14159265f / 180.0f);
  for (size_t i = 0; i < 64; ++i) {
    float rec[9];
    std::memcpy(rec, ply.data() + body + i * 36, 36);
    EXPECT_NEAR(rec[2], 0.0f, 1e-6f);
    EXPECT_NEAR(rec[5], 1.0f, 1e-6f);  // normal +z
    EXPECT_NEAR(rec[6], c, 1e-5f);
    EXPECT_NEAR(rec[7], 0.0f, 1e-5f);
    EXPECT_NEAR(rec[8], s, 1e-5f);
  }
}

}  // namespace
}  // namespace pelt
