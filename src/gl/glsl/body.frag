// The body where no micropolygon covers it: u_body_gray counted as drawn (times the surface
// layer's colour when each micropolygon is tinted, per image), or nothing (alpha 0).
uniform float u_body_gray;
uniform int u_body_tint;
layout(binding = 1) uniform sampler2D u_surface;
layout(location = 0) out vec4 o_color;
void main() {
  if (u_body_gray < 0.0) {
    o_color = vec4(0.0);
    return;
  }
  vec3 tint = u_body_tint != 0 ? texelFetch(u_surface, ivec2(gl_FragCoord.xy), 0).rgb : vec3(1.0);
  o_color = vec4(u_body_gray * tint, 1.0);
}
