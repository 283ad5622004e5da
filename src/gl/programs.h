#pragma once
// The backend's GL programs, compiled once per renderer for the scene's shading (BTF, Lambert
// or white) and pattern mode (layered: all thresholds in one draw, or one draw per threshold).

#include <pelt/gl/objects.h>

namespace pelt::gl {

enum class Shading { Btf, Lambert, White };

struct Programs {
  Program surface, body, body_layered, build, pattern, pattern_layered, resolve, fill, composite, display;
};

// Compiles and links every program; throws GlError with the driver's message mapped to the
// sources. `layered` needs GL_ARB_shader_viewport_layer_array (the layered programs stay empty
// without it).
Programs compile_programs(Shading shading, bool layered);

// Whether the current context can write gl_Layer from a vertex shader.
bool has_vertex_layer();

}  // namespace pelt::gl
