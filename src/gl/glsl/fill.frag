// composite.cpp's fill_surface: a pixel the pattern covers where the surface was not drawn takes
// the mean colour of the drawn surface pixels at the smallest chessboard distance (up to
// u_radius), searched ring by ring; other pixels keep the surface's colour.
layout(binding = 0) uniform sampler2D u_surface;
layout(binding = 1) uniform sampler2D u_pattern;
uniform int u_radius;
layout(location = 0) out vec4 o_color;

ivec2 g_size;
void take(ivec2 q, inout vec3 sum, inout int n) {
  if (q.x < 0 || q.y < 0 || q.x >= g_size.x || q.y >= g_size.y) return;
  vec4 s = texelFetch(u_surface, q, 0);
  if (s.a <= 0.0) return;
  sum += s.rgb;
  n++;
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  g_size = textureSize(u_surface, 0);
  vec4 c = texelFetch(u_surface, p, 0);
  o_color = c;
  if (c.a > 0.0 || texelFetch(u_pattern, p, 0).a <= 0.0) return;
  for (int d = 1; d <= u_radius; ++d) {
    vec3 sum = vec3(0.0);
    int n = 0;
    for (int k = -d; k <= d; ++k) {
      take(p + ivec2(k, -d), sum, n);
      take(p + ivec2(k, d), sum, n);
    }
    for (int k = -d + 1; k <= d - 1; ++k) {
      take(p + ivec2(-d, k), sum, n);
      take(p + ivec2(d, k), sum, n);
    }
    if (n > 0) {
      o_color = vec4(sum / float(n), 0.0);  // alpha stays 0: filled, not drawn
      return;
    }
  }
}
