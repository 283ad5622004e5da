// pelt view under Xvfb: a few frames, a screenshot, compared with the headless GL render of the
// same camera; and the panel drawn over it.
#include "gl_testing.h"

#ifdef PELT_HAVE_VIEWER
#include <pelt/io/image_io.h>

#include "testing.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <sys/wait.h>

// Skips the test where there is no virtual X server to run pelt view in.
#define PELT_REQUIRE_XVFB()                                                                       \
  do {                                                                                            \
    PELT_REQUIRE_GL();                                                                            \
    if (!have_xvfb())                                                                             \
      GTEST_SKIP() << "xvfb-run / Xvfb not installed (scripts/setup.sh installs xvfb and xauth)"; \
  } while (0)

namespace fs = std::filesystem;

namespace pelt::gl {
namespace {

bool have_xvfb() {
  return std::system("command -v xvfb-run >/dev/null 2>&1 && command -v Xvfb >/dev/null 2>&1") == 0;
}

// The bundled bunny scene at w x h with `count` points, as pelt view and pelt render take it.
std::string bunny_args(int w, int h, int count) {
  const std::string scene = (fs::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json").string();
  return testing::shell_quote(scene) + " --width " + std::to_string(w) + " --height " + std::to_string(h) +
         " --set sampling.count=" + std::to_string(count);
}

// Runs `pelt view ARGS` in a virtual X server; returns the exit status, stderr in *err.
int run_view(const std::string& args, const fs::path& log, std::string* err) {
  const std::string cmd = "xvfb-run -a -s '-screen 0 800x600x24' '" + std::string(PELT_BINARY) + "' view " +
                          args + " >'" + log.string() + "' 2>&1 </dev/null";
  const int rc = std::system(cmd.c_str());
  *err = pelt::testing::read_text(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

}  // namespace

TEST(GlViewer, ScreenshotUnderXvfbShowsTheScene) {
  PELT_REQUIRE_XVFB();
  pelt::testing::TempDir tmp;
  const std::string common = bunny_args(400, 300, 4000);
  std::string err;
  ASSERT_EQ(run_view(common + " --frames 3 --no-panel --screenshot '" + (tmp / "scene.png").string() + "'",
                     tmp / "log1", &err),
            0)
      << err;
  EXPECT_NE(err.find("saved"), std::string::npos) << err;
  ASSERT_EQ(run_view(common + " --frames 3 --screenshot '" + (tmp / "panel.png").string() + "'", tmp / "log2",
                     &err),
            0)
      << err;
  const auto r =
      pelt::testing::run_pelt("render " + common + " --backend gl -o '" + (tmp / "gl.png").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;

  const Image shot = read_image(tmp / "scene.png"), panel = read_image(tmp / "panel.png"),
              ref = read_image(tmp / "gl.png");
  ASSERT_EQ(shot.width(), 400);
  ASSERT_EQ(shot.height(), 300);
  // The window shows the scene: the same picture as the headless render of the same camera.
  const double p = pelt::testing::psnr(shot, ref, {0, 0, 400, 300});
  std::printf("viewer screenshot vs headless GL render: PSNR %.1f dB\n", p);
  EXPECT_GE(p, 35.0);
  // ... and not an empty window: the bunny covers a good part of it.
  size_t object = 0;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 400; ++x) object += linear_to_srgb(ref.at(x, y, 0)) < 0.9f;
  EXPECT_GT(object, size_t(400 * 300 / 10));
  // With the panel: it is drawn at the top left (300 pixels wide), the rest of the window unchanged.
  EXPECT_LT(pelt::testing::psnr(panel, shot, {8, 8, 300, 60}), 30.0);
  EXPECT_GE(pelt::testing::psnr(panel, shot, {320, 0, 400, 300}), 35.0);
}

// --orbit-step turns the camera each frame: after 3 frames of 30° the window shows the scene from
// azimuth 90°, as the headless render with that camera does.
TEST(GlViewer, OrbitStepTurnsTheCamera) {
  PELT_REQUIRE_XVFB();
  pelt::testing::TempDir tmp;
  const std::string common = bunny_args(200, 160, 3000);
  std::string err;
  ASSERT_EQ(run_view(common + " --frames 3 --orbit-step 30 --no-panel --screenshot '" +
                         (tmp / "turned.png").string() + "'",
                     tmp / "log", &err),
            0)
      << err;
  const auto r90 =
      pelt::testing::run_pelt("render " + common + " --set camera.azimuth_deg=90 --backend gl -o '" +
                              (tmp / "r90.png").string() + "'");
  const auto r0 =
      pelt::testing::run_pelt("render " + common + " --backend gl -o '" + (tmp / "r0.png").string() + "'");
  ASSERT_EQ(r90.status, 0) << r90.err;
  ASSERT_EQ(r0.status, 0) << r0.err;
  const Image turned = read_image(tmp / "turned.png");
  const double at90 = pelt::testing::psnr(turned, read_image(tmp / "r90.png"), {0, 0, 200, 160});
  const double at0 = pelt::testing::psnr(turned, read_image(tmp / "r0.png"), {0, 0, 200, 160});
  std::printf("orbit: screenshot vs azimuth 90: %.1f dB, vs azimuth 0: %.1f dB\n", at90, at0);
  EXPECT_GE(at90, 35.0);
  EXPECT_LT(at0, 30.0);
}

TEST(GlViewer, ScreenshotWithoutFramesIsAUsageError) {
  const auto r = pelt::testing::run_pelt("view --screenshot x.png");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--frames"), std::string::npos) << r.err;
}

}  // namespace pelt::gl
#endif
