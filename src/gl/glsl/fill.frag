// One step of composite.cpp's fill_surface: a pixel the surface did not reach takes the mean of
// its known 3 x 3 neighbours and becomes known. Alpha holds "known" (the colour's own alpha is 1
// where the surface was drawn, so the first step reads the surface layer itself).
layout(binding = 0) uniform sampler2D u_src;
layout(location = 0) out vec4 o_color;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  ivec2 size = textureSize(u_src, 0);
  vec4 c = texelFetch(u_src, p, 0);
  if (c.a > 0.0) {
    o_color = c;
    return;
  }
  vec3 sum = vec3(0.0);
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      ivec2 q = p + ivec2(dx, dy);
      if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) continue;
      vec4 s = texelFetch(u_src, q, 0);
      if (s.a > 0.0) {
        sum += s.rgb;
        n++;
      }
    }
  }
  o_color = n > 0 ? vec4(sum / float(n), 1.0) : vec4(c.rgb, 0.0);
}
