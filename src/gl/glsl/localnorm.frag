// composite.cpp's LocalMean::apply: the pattern with the gray of every covered pixel multiplied
// by its factor, interpolated between the blocks' (localmean.frag) along the column first, then
// along the row, as on the CPU (whose rows run from the image's top: GL's run from its bottom).
layout(binding = 1) uniform sampler2D u_pattern;  // rgb + coverage
layout(binding = 2) uniform sampler2D u_local;    // per block, 1 over the local mean gray
uniform int u_block;
uniform ivec2 u_blocks;
layout(location = 0) out vec4 o_color;

// LocalMean::tap: the blocks i0, i1 and the weight f of i1 at pixel coordinate i (i1 = i0 at the
// image's edges).
void tap(int i, int blocks, out int i0, out int i1, out float f) {
  float t = (float(i) + 0.5) / float(u_block) - 0.5;
  i0 = 0, i1 = 0, f = 0.0;
  if (!(t > 0.0)) return;
  int k = int(t);
  if (k >= blocks - 1) {
    i0 = i1 = blocks - 1;
    return;
  }
  i0 = k, i1 = k + 1, f = t - float(k);
}

float block_factor(int bx, int by) { return texelFetch(u_local, ivec2(bx, u_blocks.y - 1 - by), 0).r; }

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 pat = texelFetch(u_pattern, p, 0);
  if (pat.a > 0.0) {
    int x0, x1, y0, y1;
    float fx, fy;
    tap(p.x, u_blocks.x, x0, x1, fx);
    tap(textureSize(u_pattern, 0).y - 1 - p.y, u_blocks.y, y0, y1, fy);
    float a = block_factor(x0, y0), b = block_factor(x0, y1);
    float c0 = a + fy * (b - a);
    a = block_factor(x1, y0), b = block_factor(x1, y1);
    float c1 = a + fy * (b - a);
    pat.rgb *= c0 + fx * (c1 - c0);
  }
  o_color = pat;
}
