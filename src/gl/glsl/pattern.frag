// Texel fetch and alpha test (§4.4): the unit's views in a texture array with their mip
// pyramids (premultiplied gray, alpha), sampled trilinearly at the micropolygon's level; blended
// views combined premultiplied (UnitSampler in render/renderer.cpp); below the threshold the
// fragment is discarded, so it writes neither colour nor depth.
in vec2 v_uv;
flat in ivec4 v_img;
flat in vec4 v_wl;
flat in vec3 v_tint;
flat in float v_threshold;
layout(binding = 0) uniform sampler2DArray u_unit;
layout(location = 0) out vec4 o_color;

void main() {
  // Outside the image nothing of the material lies (UnitTexture::sample); interpolation may
  // step a hair over the quad's edge.
  vec2 uv = v_uv;
  if (uv.x < -1e-4 || uv.x > 1.0001 || uv.y < -1e-4 || uv.y > 1.0001) discard;
  uv = clamp(uv, 0.0, 1.0);
  float g = 0.0, a = 0.0;
  if (v_img.w == 1) {
    vec2 s = textureLod(u_unit, vec3(uv, float(v_img.x)), v_wl.w).rg;
    a = s.y;
    g = a > 1e-6 ? s.x / a : 0.0;
  } else {
    float ga = 0.0, aa = 0.0;
    for (int i = 0; i < v_img.w; ++i) {
      vec2 s = textureLod(u_unit, vec3(uv, float(v_img[i])), v_wl.w).rg;
      float gi = s.y > 1e-6 ? s.x / s.y : 0.0;
      ga += v_wl[i] * gi * s.y;
      aa += v_wl[i] * s.y;
    }
    a = aa;
    g = aa > 1e-6 ? ga / aa : 0.0;
  }
  if (!(a >= v_threshold)) discard;
  o_color = vec4(g * v_tint, 1.0);
}
