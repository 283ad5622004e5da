// Compositing (render/composite.cpp): per pixel final = surface × pattern gray with the
// pattern's coverage as silhouette; per image the tinted pattern over the background; without a
// pattern the surface alone. Straight (unpremultiplied) RGBA, as over() on the CPU.
layout(binding = 0) uniform sampler2D u_surface;  // filled surface (per pixel) or the surface
layout(binding = 1) uniform sampler2D u_pattern;  // rgb + coverage
uniform int u_mode;                               // 0 per pixel, 1 per image, 2 surface only
uniform vec4 u_background;
layout(location = 0) out vec4 o_color;

vec4 over(vec3 c, float cov, vec4 bg) {
  float a = cov + (1.0 - cov) * bg.w;
  if (a <= 0.0) return vec4(0.0);
  return vec4((cov * c + (1.0 - cov) * bg.w * bg.rgb) / a, a);
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 s = texelFetch(u_surface, p, 0);
  if (u_mode == 2) {
    o_color = over(s.rgb, s.a, u_background);
    return;
  }
  vec4 pat = texelFetch(u_pattern, p, 0);
  o_color = u_mode == 0 ? over(s.rgb * pat.rgb, pat.a, u_background) : over(pat.rgb, pat.a, u_background);
}
