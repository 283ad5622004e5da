// pelt render --frames and the production outputs, end to end: frame ranges and '#' names,
// frame-by-frame determinism, the multi-layer EXR, metadata, --samples coverage, --layers in
// -o's format, --video, and the errors of each.
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/io/image_layers.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <cmath>
#include <cstdlib>
#include <set>

namespace fs = std::filesystem;
namespace pt = pelt::testing;

namespace pelt {
namespace {

std::string q(const fs::path& p) {
  return pt::shell_quote(p.string());
}

// The bunny with the fur unit and BTF, small, on a turntable, lit by a light that follows the camera.
fs::path turntable_scene(const fs::path& dir, const std::string& animation = "") {
  const fs::path d = pt::data_dir();
  const fs::path scene = dir / "scene.json";
  pt::write_text(
      scene,
      "{\"mesh\": \"" + (d / "meshes/bunny.obj").string() + "\", \"unit\": {\"path\": \"" +
          (d / "units/fur").string() + "\"}, \"btf\": {\"path\": \"" + (d / "btf/fur.pbtf").string() +
          "\", \"offset\": 0.01}, \"sampling\": {\"count\": 1500}, "
          "\"lights\": [{\"direction\": [0.3, 0.6, 0.75], \"follow_camera\": true}], "
          "\"image\": {\"width\": 48, \"height\": 48}, \"animation\": " +
          (animation.empty() ? std::string("{\"camera\": {\"turntable\": {\"frames\": 12}}}") : animation) +
          "}");
  return scene;
}

std::set<float> levels(const Image& img) {
  return std::set<float>(img.data().begin(), img.data().end());
}

std::string value_of(const ImageMetadata& m, const std::string& key) {
  for (const auto& [k, v] : m)
    if (k == key) return v;
  return "<none>";
}

}  // namespace

TEST(RenderFrames, AFrameIsTheSameBytesWhicheverFramesTheRunRenders) {
  pt::TempDir tmp;
  const fs::path scene = turntable_scene(tmp.path());
  fs::create_directories(tmp / "a"), fs::create_directories(tmp / "b");
  auto r =
      pt::run_pelt("render -q " + q(scene) + " --threads 2 --frames 1-4 -o " + q(tmp / "a/out_####.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  r = pt::run_pelt("render -q " + q(scene) + " --frames 3-4 -o " + q(tmp / "b/out_####.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"out_0001.png", "out_0002.png", "out_0003.png", "out_0004.png"})
    EXPECT_TRUE(fs::is_regular_file(tmp / "a" / f)) << f;
  EXPECT_FALSE(fs::exists(tmp / "b/out_0001.png"));
  for (const char* f : {"out_0003.png", "out_0004.png"})
    EXPECT_EQ(read_file(tmp / "a" / f), read_file(tmp / "b" / f)) << f;
  // Nor on the machine's core count: one thread gives the same bytes as two.
  fs::create_directories(tmp / "c");
  r = pt::run_pelt("render -q " + q(scene) + " --threads 1 --frames 3 -o " + q(tmp / "c/out_####.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_file(tmp / "c/out_0003.png"), read_file(tmp / "a/out_0003.png"));
  // The camera turns: frames differ; the stable metadata names the frame and has no timings.
  EXPECT_NE(read_file(tmp / "a/out_0001.png"), read_file(tmp / "a/out_0002.png"));
  const ImageMetadata m = read_png_text(tmp / "a/out_0003.png");
  EXPECT_EQ(value_of(m, "pelt.frame"), "3");
  EXPECT_EQ(value_of(m, "pelt.render_time"), "<none>");
  EXPECT_EQ(value_of(m, "pelt.scene"), scene.string());
  EXPECT_EQ(value_of(m, "pelt.scene_hash").rfind("fnv1a64:", 0), 0u);
  // A step, and one padding per '#'.
  r = pt::run_pelt("render -q " + q(scene) + " --frames 1-5x4 -o " + q(tmp / "b/s##.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(tmp / "b/s01.png"));
  EXPECT_TRUE(fs::is_regular_file(tmp / "b/s05.png"));
  EXPECT_FALSE(fs::exists(tmp / "b/s02.png"));
  EXPECT_EQ(read_file(tmp / "b/s01.png"), read_file(tmp / "a/out_0001.png"));
}

TEST(RenderFrames, BadRangesAndKeyframesExitTwoNamingTheProblem) {
  pt::TempDir tmp;
  const fs::path scene = turntable_scene(tmp.path());
  auto r = pt::run_pelt("render -q " + q(scene) + " --frames 1-4 -o " + q(tmp / "out.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("a frame range needs '#'"), std::string::npos) << r.err;
  r = pt::run_pelt("render -q " + q(scene) + " --frames 4-2 -o " + q(tmp / "o_#.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--frames: '4-2'"), std::string::npos) << r.err;
  r = pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "o_#.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("give --frames"), std::string::npos) << r.err;
  const fs::path bad = turntable_scene(
      tmp.path(),
      R"({"camera": {"keyframes": [{"frame": 5, "eye": [0, 0, 3]}, {"frame": 2, "eye": [1, 0, 3]}]}})");
  r = pt::run_pelt("render -q " + q(bad) + " --frames 1-2 -o " + q(tmp / "o_#.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("pelt: error: " + bad.string() + ": animation.camera.keyframes.1.frame"),
            std::string::npos)
      << r.err;
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_NE(e.path().extension(), ".png") << e.path();
}

// Every file the scene reads is an input no output may replace: a second object's uv map too.
TEST(RenderOutputs, NoOutputOverAMapTheSceneReads) {
  pt::TempDir tmp;
  fs::copy_file(fs::path(PELT_SOURCE_DIR) / "examples/grooms/color.png", tmp / "color.png");
  const fs::path scene = tmp / "mapped.json";
  pt::write_text(scene, "{\"objects\": [{\"mesh\": \"" + (pt::data_dir() / "meshes/bunny.obj").string() +
                            "\"}, {\"mesh\": \"" + (pt::data_dir() / "meshes/spot_uv.obj").string() +
                            "\", \"maps\": {\"color\": \"color.png\"}}], \"sampling\": {\"count\": 200}, "
                            "\"image\": {\"width\": 32, \"height\": 32}}");
  const std::string before = pt::read_text(tmp / "color.png");
  const auto r = pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "color.png"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("input"), std::string::npos) << r.err;
  EXPECT_EQ(pt::read_text(tmp / "color.png"), before);
}

TEST(RenderOutputs, ExrHoldsEveryLayerWithMetadata) {
  pt::TempDir tmp;
  const fs::path scene = turntable_scene(tmp.path());
  const auto r = pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "f.exr") +
                              " --precision half --set a=1" + " --layers " + q(tmp / "layers"));
  ASSERT_EQ(r.status, 2);  // an unknown key: the --set is checked like the file
  const auto ok = pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "f.exr") +
                               " --precision half --set exposure=1.5 --layers " + q(tmp / "layers"));
  ASSERT_EQ(ok.status, 0) << ok.err;
  const fs::path f = tmp / "f.exr";
  const std::vector<std::string> want{"A",         "B",          "G",         "N.X",       "N.Y",
                                      "N.Z",       "R",          "btf.A",     "btf.B",     "btf.G",
                                      "btf.R",     "coverage.Y", "depth.Z",   "pattern.A", "pattern.B",
                                      "pattern.G", "pattern.R",  "pointid.id"};
  EXPECT_EQ(read_exr_channel_names(f), want);
  EXPECT_TRUE(exr_channel_is_half(f, "R"));
  EXPECT_FALSE(exr_channel_is_half(f, "pointid.id"));  // ids stay float: half holds integers only to 2048
  const Image z = read_exr_channel(f, "depth.Z"), cov = read_exr_channel(f, "coverage.Y");
  size_t finite = 0, empty = 0;
  for (float v : z.data()) {
    if (!std::isfinite(v)) {
      ++empty;
      continue;
    }
    EXPECT_GT(v, 0.0f);
    ++finite;
  }
  EXPECT_GT(finite, 100u);  // the bunny
  EXPECT_GT(empty, 100u);   // the background
  EXPECT_EQ(levels(cov).size(), 4u) << "three thresholds: 0, 1/3, 2/3, 1";
  const ImageMetadata m = read_exr_metadata(f);
  EXPECT_EQ(value_of(m, "pelt.overrides"), "exposure=1.5");
  EXPECT_EQ(value_of(m, "Software").rfind("pelt ", 0), 0u);
  EXPECT_NE(value_of(m, "pelt.render_time"), "<none>");  // a still: timings too
  // --layers in -o's format: EXR, depth included.
  for (const char* l :
       {"pattern.exr", "coverage.exr", "btf.exr", "final.exr", "depth.exr", "normal.exr", "pointid.exr"})
    EXPECT_TRUE(fs::is_regular_file(tmp / "layers" / l)) << l;
  EXPECT_FALSE(fs::exists(tmp / "layers/final.png"));
  EXPECT_EQ(read_exr_channel_names(tmp / "layers/depth.exr"), std::vector<std::string>({"Z"}));
}

TEST(RenderOutputs, SamplesGiveCoverageMoreLevels) {
  pt::TempDir tmp;
  const fs::path scene = turntable_scene(tmp.path());
  const auto r = pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "s.exr") + " --samples 3");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image cov = read_exr_channel(tmp / "s.exr", "coverage.Y");
  EXPECT_EQ(cov.width(), 48);
  EXPECT_GT(levels(cov).size(), 10u);
  // Over a transparent background the final alpha is as fine.
  ASSERT_EQ(pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "t.exr") +
                         " --samples 3 --set image.background=transparent")
                .status,
            0);
  EXPECT_GT(levels(read_exr_channel(tmp / "t.exr", "A")).size(), 10u);
  const auto png = pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "s.png") +
                                " --samples 2 --layers " + q(tmp / "l") + " --frames 2 ");
  ASSERT_EQ(png.status, 0) << png.err;
  for (const char* l : {"pattern.png", "pattern.exr", "coverage.png", "btf.png", "final.png"})
    EXPECT_TRUE(fs::is_regular_file(tmp / "l" / l)) << l;
  EXPECT_GT(levels(read_image_data(tmp / "l/coverage.png")).size(), 4u);
}

TEST(RenderOutputs, VideoThroughFfmpegOrAClearError) {
  pt::TempDir tmp;
  const fs::path scene = turntable_scene(tmp.path());
  const std::string args =
      "render -q " + q(scene) + " --frames 1-3 -o " + q(tmp / "f_###.png") + " --video " + q(tmp / "v.mp4");
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", tmp.path().c_str(), 1);  // no ffmpeg here
  const auto none = pt::run_pelt(args);
  setenv("PATH", path.c_str(), 1);
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find(tmp.path().string() + "/v.mp4: --video needs ffmpeg"), std::string::npos)
      << none.err;
  EXPECT_FALSE(fs::exists(tmp / "f_001.png"));
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0) GTEST_SKIP() << "ffmpeg is not installed";
  const auto r = pt::run_pelt(args);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(fs::file_size(tmp / "v.mp4"), 100u);
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST(BenchFlicker, ReportsTheFurAgainstTheBareBody) {
  pt::TempDir tmp;
  const fs::path scene = turntable_scene(tmp.path());
  const auto r = pt::run_pelt("bench " + q(scene) + " --flicker --frames 3 --width 40 --height 40 --json -q");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key : {"\"body\": {\"mean\": ", "\"nearest\": {\"mean\": ", "\"blend\": {\"mean\": "})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << " in " << r.out;
  // The body turns, so it changes; the fur changes more (its strands move over the pixels).
  const double body = std::stod(r.out.substr(r.out.find("\"body\": {\"mean\": ") + 18));
  const size_t at = r.out.find("\"ratio\": ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(body, 0.0);
  EXPECT_GT(std::stod(r.out.substr(at + 9)), 1.0);
}

}  // namespace pelt
