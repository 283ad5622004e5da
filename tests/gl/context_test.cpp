#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include <pelt/gl/objects.h>

#include <cstdlib>

namespace pelt::gl {

TEST(GlContext, HeadlessContextIsOpenGl43OrLater) {
  PELT_REQUIRE_GL();
  const DriverInfo d = current_driver();
  EXPECT_TRUE(d.major > 4 || (d.major == 4 && d.minor >= 3)) << d.summary();
  EXPECT_FALSE(d.renderer.empty());
  std::printf("driver: %s\n", d.summary().c_str());
}

TEST(GlContext, DisabledDriverGivesTheMessage) {
  setenv("PELT_GL_DISABLE", "1", 1);
  std::string why;
  const bool ok = gl_available(&why);
  unsetenv("PELT_GL_DISABLE");
  EXPECT_FALSE(ok);
  EXPECT_EQ(why.rfind("no OpenGL 4.x driver found: ", 0), 0u) << why;
  EXPECT_NE(why.find("PELT_GL_DISABLE"), std::string::npos) << why;
}

TEST(GlProgram, CompileErrorNamesTheSourceAndLine) {
  PELT_REQUIRE_GL();
  const char* good = "layout(local_size_x = 1) in;\nvoid main() {}\n";
  const char* bad = "layout(local_size_x = 1) in;\nvoid main() {\n  float x = undefined_thing;\n}\n";
  EXPECT_NO_THROW(Program::compute("ok", {{"ok.comp", good}}));
  try {
    Program::compute("broken", {{"common.glsl", "float helper() { return 1.0; }\n"}, {"broken.comp", bad}});
    FAIL() << "expected a compile error";
  } catch (const GlError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'broken'"), std::string::npos) << m;
    EXPECT_NE(m.find("compute stage"), std::string::npos) << m;
    EXPECT_NE(m.find("broken.comp:3"), std::string::npos) << m;
    EXPECT_NE(m.find("undefined_thing;"), std::string::npos) << m;  // the offending line is quoted
  }
}

TEST(GlProgram, ExplainsMesaAndNvidiaLogs) {
  const std::vector<ShaderSource> src{{"a.glsl", "line one\nline two\n"}, {"b.glsl", "x\ny = z;\n"}};
  // Header on line 1, a.glsl on lines 2-3, b.glsl on lines 4-5.
  const std::vector<int> starts{1, 2, 4};
  const std::string mesa = explain_shader_log("0:5(5): error: `z' undeclared\n", src, starts);
  EXPECT_NE(mesa.find("b.glsl:2: error: `z' undeclared"), std::string::npos) << mesa;
  EXPECT_NE(mesa.find("2 | y = z;"), std::string::npos) << mesa;
  const std::string nv = explain_shader_log("0(3) : error C1008: undefined variable\n", src, starts);
  EXPECT_NE(nv.find("a.glsl:2: error C1008"), std::string::npos) << nv;
  EXPECT_NE(nv.find("2 | line two"), std::string::npos) << nv;
}

TEST(GlContext, ComputeShaderRuns) {
  PELT_REQUIRE_GL();
  const char* cs = R"(layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Data { float v[]; };
void main() { uint i = gl_GlobalInvocationID.x; v[i] = float(i) * 2.0; })";
  Program p = Program::compute("double", {{"double.comp", cs}});
  Buffer b = make_buffer();
  std::vector<float> init(256, -1.0f);
  buffer_data(b, init);
  p.use();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, b.id());
  glDispatchCompute(4, 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<float> out(256);
  glGetNamedBufferSubData(b.id(), 0, 256 * sizeof(float), out.data());
  check_gl("compute readback");
  for (int i = 0; i < 256; ++i) ASSERT_EQ(out[size_t(i)], 2.0f * float(i));
}

}  // namespace pelt::gl
#else
TEST(GlContext, BuiltWithoutGl) {
  PELT_REQUIRE_GL();
}
#endif
