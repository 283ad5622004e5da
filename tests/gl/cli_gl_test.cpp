// `pelt render --backend gl`, and what happens where no OpenGL driver exists.
#include "gl_testing.h"

#include <pelt/io/image_io.h>

#include "testing.h"

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace pelt {
namespace {
std::string small_scene() {
  return testing::shell_quote((fs::path(PELT_SOURCE_DIR) / "examples/bunny_fur.json").string()) +
         " --width 96 --height 80 --set sampling.count=2000";
}
}  // namespace

TEST(GlCli, RenderBackendGlWritesTheImage) {
  PELT_REQUIRE_GL();
  pelt::testing::TempDir tmp;
  const auto r =
      pelt::testing::run_pelt("render " + small_scene() + " --backend gl -o '" + (tmp / "gl.png").string() +
                              "' --layers '" + (tmp / "layers").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("gl: "), std::string::npos) << r.out;  // names the GL renderer
  const Image img = read_image(tmp / "gl.png");
  EXPECT_EQ(img.width(), 96);
  EXPECT_TRUE(fs::exists(tmp / "layers/final.png"));
  EXPECT_TRUE(fs::exists(tmp / "layers/btf.png"));
}

TEST(GlCli, NoDriverSaysSoAndTheCpuPathStillWorks) {
  pelt::testing::TempDir tmp;
  setenv("PELT_GL_DISABLE", "1", 1);
  const auto gl = pelt::testing::run_pelt("render " + small_scene() + " --backend gl -o '" +
                                          (tmp / "gl.png").string() + "'");
  const auto cpu =
      pelt::testing::run_pelt("render " + small_scene() + " -o '" + (tmp / "cpu.png").string() + "'");
  unsetenv("PELT_GL_DISABLE");
  EXPECT_NE(gl.status, 0);
#ifdef PELT_HAVE_GL
  EXPECT_NE(gl.err.find("pelt: error: no OpenGL 4.x driver found: "), std::string::npos) << gl.err;
#else
  EXPECT_NE(gl.err.find("without the OpenGL backend"), std::string::npos) << gl.err;
#endif
  EXPECT_FALSE(fs::exists(tmp / "gl.png"));
  EXPECT_EQ(cpu.status, 0) << cpu.err;
  EXPECT_TRUE(fs::exists(tmp / "cpu.png"));
}

TEST(GlCli, UnknownBackendIsAUsageError) {
  const auto r = pelt::testing::run_pelt("render " + small_scene() + " --backend vulkan -o x.png");
  EXPECT_EQ(r.status, 2) << r.err;
}

}  // namespace pelt
