#include "gl_testing.h"

#ifdef PELT_HAVE_GL
#include "../../src/gl/programs.h"

namespace pelt::gl {

// Every program of the backend compiles and links for each shading, layered or not.
TEST(GlPrograms, AllCompileAndLink) {
  PELT_REQUIRE_GL();
  for (Shading s : {Shading::Btf, Shading::Lambert, Shading::White}) {
    Programs p;
    ASSERT_NO_THROW(p = compile_programs(s, has_vertex_layer()));
    EXPECT_TRUE(p.surface && p.build && p.pattern && p.body && p.resolve && p.fill && p.composite &&
                p.display);
    if (has_vertex_layer()) {
      EXPECT_TRUE(p.pattern_layered && p.body_layered);
    }
  }
}

}  // namespace pelt::gl
#endif
