// composite.cpp's LocalMean::build: one fragment per block of u_block x u_block pixels of the
// pattern (block rows counted from the image's top, as on the CPU; this target's rows run
// bottom-up like every GL image, so its row j is block row u_blocks.y - 1 - j). Writes 1 over
// the block's coverage-weighted mean gray, or 1 where the block covers nothing.
layout(binding = 1) uniform sampler2D u_pattern;  // rgb + coverage (gray in r)
uniform int u_block;
uniform ivec2 u_blocks;
layout(location = 0) out vec4 o_color;

void main() {
  ivec2 size = textureSize(u_pattern, 0);
  int bx = int(gl_FragCoord.x), by = u_blocks.y - 1 - int(gl_FragCoord.y);
  int x0 = bx * u_block, x1 = min(size.x, x0 + u_block), y0 = by * u_block, y1 = min(size.y, y0 + u_block);
  float ga = 0.0, a = 0.0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      vec4 p = texelFetch(u_pattern, ivec2(x, size.y - 1 - y), 0);
      ga += p.r * p.a;
      a += p.a;
    }
  float n = float((x1 - x0) * (y1 - y0));
  float mg = ga / n, ma = a / n;
  o_color = vec4(mg > 0.0 && ma > 0.0 ? ma / mg : 1.0, 0.0, 0.0, 1.0);
}
