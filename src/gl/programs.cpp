#include "programs.h"

#include "glsl.h"

#include <cmath>
#include <cstring>

namespace pelt::gl {

bool has_vertex_layer() {
  GLint n = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &n);
  for (GLint i = 0; i < n; ++i) {
    const char* e = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
    if (e && (std::strcmp(e, "GL_ARB_shader_viewport_layer_array") == 0 ||
              std::strcmp(e, "GL_AMD_vertex_shader_layer") == 0))
      return true;
  }
  return false;
}

void set_btf_uniforms(const Program& p, const LowPassBtf& btf, const BtfTables& t, float uv_scale) {
  glProgramUniform1i(p.id(), p.uniform("u_btf_k"), btf.k());
  glProgramUniform1i(p.id(), p.uniform("u_btf_views"), btf.view_count());
  glProgramUniform1i(p.id(), p.uniform("u_btf_lights"), btf.light_count());
  glProgramUniform1uiv(p.id(), p.uniform("u_hemi_header"), 24, t.header);
  glProgramUniform1uiv(p.id(), p.uniform("u_hemi_base"), 2, t.base);
  glProgramUniform1f(p.id(), p.uniform("u_fade_cos"), std::cos(radians(btf.light_fade_start_deg())));
  glProgramUniform1f(p.id(), p.uniform("u_end_cos"), btf.light_fade_end_cos());
  glProgramUniform1i(p.id(), p.uniform("u_lights_below"), btf.lights_below_horizon() ? 1 : 0);
  glProgramUniform1f(p.id(), p.uniform("u_uv_scale"), uv_scale);
}

Programs compile_programs(Shading shading, bool layered) {
  const char* shade_define = shading == Shading::Btf       ? "SHADE_BTF"
                             : shading == Shading::Lambert ? "SHADE_LAMBERT"
                                                           : "SHADE_WHITE";
  auto src = [](const char* name) { return ShaderSource{name, glsl(name)}; };
  const std::vector<std::string> shade{shade_define};
  // gl_Layer in a vertex shader: the ARB extension (or AMD's older one) must be enabled first.
  std::vector<std::string> layer{"#extension GL_ARB_shader_viewport_layer_array : enable",
                                 "#extension GL_AMD_vertex_shader_layer : enable", "LAYERED"};
  Programs p;
  p.surface = Program::graphics("surface", {src("common.glsl"), src("shading.glsl"), src("surface.vert")},
                                {src("common.glsl"), src("shading.glsl"), src("surface.frag")}, shade);
  p.build = Program::compute("build", {src("common.glsl"), src("shading.glsl"), src("build.comp")}, shade);
  p.body = Program::graphics("body", {src("common.glsl"), src("body.vert")}, {src("body.frag")});
  p.pattern = Program::graphics("pattern", {src("common.glsl"), src("pattern.vert")}, {src("pattern.frag")});
  if (layered) {
    p.body_layered = Program::graphics("body (layered)", {src("common.glsl"), src("body.vert")},
                                       {src("body.frag")}, layer);
    p.pattern_layered = Program::graphics("pattern (layered)", {src("common.glsl"), src("pattern.vert")},
                                          {src("pattern.frag")}, layer);
  }
  p.resolve = Program::graphics("resolve", {src("fullscreen.vert")}, {src("resolve.frag")});
  p.fill = Program::graphics("fill", {src("fullscreen.vert")}, {src("fill.frag")});
  p.localmean = Program::graphics("localmean", {src("fullscreen.vert")}, {src("localmean.frag")});
  p.localnorm = Program::graphics("localnorm", {src("fullscreen.vert")}, {src("localnorm.frag")});
  p.composite = Program::graphics("composite", {src("fullscreen.vert")}, {src("composite.frag")});
  p.display = Program::graphics("display", {src("fullscreen.vert")}, {src("display.frag")});
  return p;
}

}  // namespace pelt::gl
