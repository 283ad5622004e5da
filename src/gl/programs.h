#pragma once
// The backend's GL programs, compiled once per renderer for the scene's shading (BTF, Lambert
// or white) and pattern mode (layered: all thresholds in one draw, or one draw per threshold).

#include <pelt/btf/btf.h>
#include <pelt/gl/objects.h>
#include <pelt/gl/tables.h>

namespace pelt::gl {

enum class Shading { Btf, Lambert, White };

struct Programs {
  Program surface, body, body_layered, build, pattern, pattern_layered, resolve, fill, localmean, localnorm,
      composite, display;
};

// Compiles and links every program; throws GlError with the driver's message mapped to the
// sources. `layered` needs GL_ARB_shader_viewport_layer_array (the layered programs stay empty
// without it).
Programs compile_programs(Shading shading, bool layered);

// The BTF lookup's uniforms (shading.glsl) on a program: table sizes, headers, fade, uv scale.
void set_btf_uniforms(const Program& p, const LowPassBtf& btf, const BtfTables& tables, float uv_scale);

// Whether the current context can write gl_Layer from a vertex shader.
bool has_vertex_layer();

}  // namespace pelt::gl
