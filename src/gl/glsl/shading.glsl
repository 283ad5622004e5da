// Surface shading (render/shaders.h, render/btf_shader.h): the low-pass BTF looked up in the
// point's frame with the hemisphere interpolation of btf/hemisphere.h, Lambert for a bare mesh,
// or white. Exactly one of SHADE_BTF, SHADE_LAMBERT, SHADE_WHITE is defined. BTF and Lambert
// shading add the environment light where the scene has one (u_env != 0).

struct Light {
  vec4 dir_type;  // direction toward the light (unit); w: 0 directional, 1 point
  vec4 pos;
  vec4 color;
  // The shadow map (render/shadow_map.h), where shadow.x >= 0: its first texel in shadow_depth[],
  // shadow.y its size; the light camera's view-projection, eye (w: 1 orthographic), forward (w:
  // the texel scale) and the lookup's filter_texels, bias, normal_offset and lift.
  ivec4 shadow;
  mat4 shadow_view_proj;
  vec4 shadow_eye;
  vec4 shadow_forward;
  vec4 shadow_params;
  // The fur's deep opacity map (render/fur_shadow.h), where fur.x >= 0: its first float in
  // shadow_depth[] (eight a texel: z0, a1, a2, a3, m1, m2, m3, 0), fur.y its size; over the shadow
  // map's camera. fur_layers: the layers' ends past z0 (world) and the texel scale; fur_params:
  // the fur height, the slope margin in texels, the smallest |n . l| and the smallest half width.
  ivec4 fur;
  vec4 fur_layers;
  vec4 fur_params;
};
layout(std430, binding = 6) readonly buffer Lights { Light lights[]; };
uniform int u_light_count;
uniform float u_exposure;

// The shadow maps' depths (distance along the light camera's forward; +inf where empty).
layout(std430, binding = 9) readonly buffer ShadowDepth { float shadow_depth[]; };

float shadow_lit(Light L, int x, int y, float limit) {
  int size = L.shadow.y;
  if (x < 0 || y < 0 || x >= size || y >= size) return 1.0;
  return shadow_depth[L.shadow.x + y * size + x] >= limit ? 1.0 : 0.0;
}

// One texel's τ(d) of FurOpacityMap::optical_depth: each layer's amount ramps up over its mean
// depth ± the distance to the layer's nearer end (at least fur_params.w).
float fur_texel(Light L, int x, int y, float d) {
  int size = L.fur.y;
  if (x < 0 || y < 0 || x >= size || y >= size) return 0.0;
  int i = L.fur.x + 8 * (y * size + x);
  float r = d - shadow_depth[i];
  if (!(r > 0.0)) return 0.0;
  vec3 e = L.fur_layers.xyz, s0 = vec3(0.0, e.x, e.y);
  float tau = 0.0;
  for (int k = 0; k < 3; ++k) {
    float a = shadow_depth[i + 1 + k];
    if (!(a > 0.0)) continue;
    float m = shadow_depth[i + 4 + k];
    float h = max(min(m - s0[k], e[k] - m), L.fur_params.w);
    tau += a * clamp((r - m + h) / (2.0 * h), 0.0, 1.0);
  }
  return tau;
}

// FurOpacityMap::transmittance at the lifted skin point q.
float fur_transmittance(Light L, vec3 q, vec3 n, vec3 l) {
  vec4 clip = L.shadow_view_proj * vec4(q, 1.0);
  if (!(clip.w > 0.0)) return 1.0;
  float size = float(L.fur.y);
  vec2 s = vec2((clip.x / clip.w * 0.5 + 0.5) * size, (0.5 - clip.y / clip.w * 0.5) * size);
  float c = max(abs(dot(n, l)), L.fur_params.z);
  float depth = dot(q - L.shadow_eye.xyz, L.shadow_forward.xyz);
  float texel = L.shadow_eye.w > 0.5 ? L.fur_layers.w : L.fur_layers.w * max(depth, 0.0);
  float own = max(L.fur_params.x - L.shadow_params.w, 0.0) / c + L.fur_params.y * texel * sqrt(1.0 - c * c) / c;
  float d = depth - own;
  vec2 t = s - 0.5;
  ivec2 t0 = ivec2(floor(t));
  vec2 f = t - vec2(t0);
  float tau = (1.0 - f.y) * ((1.0 - f.x) * fur_texel(L, t0.x, t0.y, d) + f.x * fur_texel(L, t0.x + 1, t0.y, d)) +
              f.y * ((1.0 - f.x) * fur_texel(L, t0.x, t0.y + 1, d) + f.x * fur_texel(L, t0.x + 1, t0.y + 1, d));
  return tau > 0.0 ? exp(-tau) : 1.0;
}

// ShadowMap::body_visibility: normal offset, slope-scaled bias, box-filtered comparisons.
float body_visibility(int i, vec3 p, vec3 n, vec3 l) {
  Light L = lights[i];
  if (L.shadow.x < 0) return 1.0;
  vec3 eye = L.shadow_eye.xyz, fwd = L.shadow_forward.xyz;
  float depth_p = dot(p - eye, fwd);
  float texel = L.shadow_eye.w > 0.5 ? L.shadow_forward.w : L.shadow_forward.w * max(depth_p, 0.0);
  vec3 q = p + n * (L.shadow_params.w + L.shadow_params.z * texel);
  vec4 clip = L.shadow_view_proj * vec4(q, 1.0);
  if (!(clip.w > 0.0)) return 1.0;
  float size = float(L.shadow.y);
  vec2 s = vec2((clip.x / clip.w * 0.5 + 0.5) * size, (0.5 - clip.y / clip.w * 0.5) * size);
  float depth_q = dot(q - eye, fwd);
  float c = abs(dot(n, l));
  float tan_t = c > 0.124 ? sqrt(max(0.0, 1.0 - c * c)) / c : 8.0;
  float R = L.shadow_params.x;
  float limit = depth_q - texel * L.shadow_params.y * (1.0 + R * tan_t);
  if (R <= 0.0) return shadow_lit(L, int(floor(s.x)), int(floor(s.y)), limit);
  vec2 lo = s - R, hi = s + R;
  ivec2 t0 = ivec2(floor(lo)), t1 = ivec2(ceil(hi)) - 1;
  float sum = 0.0;
  int lit_taps = 0, taps = 0;
  for (int ty = t0.y; ty <= t1.y; ++ty) {
    float wy = min(float(ty + 1), hi.y) - max(float(ty), lo.y);
    for (int tx = t0.x; tx <= t1.x; ++tx) {
      float wx = min(float(tx + 1), hi.x) - max(float(tx), lo.x);
      float t = shadow_lit(L, tx, ty, limit);
      sum += wx * wy * t;
      lit_taps += t > 0.0 ? 1 : 0;
      ++taps;
    }
  }
  if (lit_taps == taps) return 1.0;
  if (lit_taps == 0) return 0.0;
  return clamp(sum / (4.0 * R * R), 0.0, 1.0);
}

// ShadowMap::sample's product: the body's test (normal offset, slope-scaled bias, box-filtered
// comparisons) times the fur's transmittance where it has a map.
float shadow_visibility(int i, vec3 p, vec3 n, vec3 l) {
  float body = body_visibility(i, p, n, l);
  Light L = lights[i];
  if (body <= 0.0 || L.fur.x < 0) return body;
  return body * fur_transmittance(L, p + n * L.shadow_params.w, n, l);
}

void light_at(int i, vec3 p, out vec3 l, out vec3 radiance) {
  Light L = lights[i];
  if (L.dir_type.w < 0.5) {
    l = L.dir_type.xyz;
    radiance = L.color.rgb;
    return;
  }
  vec3 d = L.pos.xyz - p;
  float d2 = max(dot(d, d), 1e-12);
  l = d / sqrt(d2);
  radiance = L.color.rgb / d2;
}

#if defined(SHADE_BTF) || defined(SHADE_LAMBERT)
// The environment's cosine-filtered radiance (render/environment.h): its prefiltered
// equirectangular map (RGB in RGBA32F, texel row 0 on the zenith, the last on the nadir), bilinear as
// Environment::irradiance, in the frame up U, forward F, right R.
uniform int u_env;
uniform vec3 u_env_up;
uniform vec3 u_env_forward;
uniform vec3 u_env_right;
layout(binding = 3) uniform sampler2D u_env_map;

vec3 env_irradiance(vec3 d) {
  vec3 n = dot(d, d) > 1e-12 ? normalize(d) : u_env_up;
  float u = 0.5 + atan(dot(n, u_env_right), -dot(n, u_env_forward)) / (2.0 * kPi);
  u -= floor(u);
  if (u >= 1.0) u = 0.0;
  float v = acos(clamp(dot(n, u_env_up), -1.0, 1.0)) / kPi;
  ivec2 sz = textureSize(u_env_map, 0);
  float x = u * float(sz.x) - 0.5, y = clamp(v * float(sz.y - 1), 0.0, float(sz.y - 1));
  float fx0 = floor(x), fy0 = floor(y);
  float fx = x - fx0, fy = y - fy0;
  int x0 = (int(fx0) + sz.x) % sz.x, x1 = (x0 + 1) % sz.x;
  int y0 = int(fy0), y1 = min(y0 + 1, sz.y - 1);
  vec3 c00 = texelFetch(u_env_map, ivec2(x0, y0), 0).rgb, c10 = texelFetch(u_env_map, ivec2(x1, y0), 0).rgb;
  vec3 c01 = texelFetch(u_env_map, ivec2(x0, y1), 0).rgb, c11 = texelFetch(u_env_map, ivec2(x1, y1), 0).rgb;
  return (1.0 - fy) * ((1.0 - fx) * c00 + fx * c10) + fy * ((1.0 - fx) * c01 + fx * c11);
}
#endif

#if defined(SHADE_BTF)
// The BTF table in the CPU layout: data[(((j * K + i) * V + view) * L + light) * 3 + c].
layout(std430, binding = 4) readonly buffer BtfData { float btf[]; };
// Hemisphere lookup tables (gl/tables.h): the view table, then the light table.
layout(std430, binding = 5) readonly buffer Hemi { uint hemi[]; };
uniform int u_btf_k;
uniform int u_btf_views;
uniform int u_btf_lights;
uniform float u_fade_cos;
uniform float u_end_cos;
uniform bool u_lights_below;
uniform float u_uv_scale;

struct DirW {
  int count;
  uvec3 idx;
  vec3 w;
};

float hf(uint i) { return uintBitsToFloat(hemi[i]); }

void push(inout DirW w, uint i, float x) {
  if (w.count == 0) {
    w.idx.x = i, w.w.x = x;
  } else if (w.count == 1) {
    w.idx.y = i, w.w.y = x;
  } else {
    w.idx.z = i, w.w.z = x;
  }
  w.count++;
}

// The equal-angle disc projection (btf/hemisphere.h disc_point).
vec2 disc_point(vec3 d) {
  float rho = sqrt(d.x * d.x + d.y * d.y);
  if (!(rho > 1e-12)) return d.z >= 0.0 ? vec2(0.0) : vec2(2.0, 0.0);
  float theta = atan(rho, d.z);
  float s = theta / (rho * (0.5 * kPi));
  return d.xy * s;
}

// HemisphereInterpolator::weights_at: barycentric in the triangle holding p (found through a
// grid over the disc), else clamped to the nearest boundary edge.
// The tables' headers (their first 12 words) as uniforms: the same for every invocation, so
// read once instead of gathered per lane. Table t (0 views, 1 lights) starts at u_hemi_base[t].
uniform uint u_hemi_header[24];
uniform uint u_hemi_base[2];

DirW hemi_weights_at(int table, vec2 p) {
  DirW w;
  w.count = 0;
  w.idx = uvec3(0u);
  w.w = vec3(0.0);
  int h = 12 * table;
  uint b = u_hemi_base[table];
  uint np = u_hemi_header[h], nt = u_hemi_header[h + 1], ne = u_hemi_header[h + 2];
  int G = int(u_hemi_header[h + 3]);
  float gh = uintBitsToFloat(u_hemi_header[h + 4]);
  uint ot = b + u_hemi_header[h + 5], oc = b + u_hemi_header[h + 6], oct = b + u_hemi_header[h + 7],
       oe = b + u_hemi_header[h + 8], op = b + u_hemi_header[h + 9];
  if (np == 1u) {
    push(w, 0u, 1.0);
    return w;
  }
  if (nt > 0u) {
    int cx = clamp(int(floor((p.x + gh) / (2.0 * gh) * float(G))), 0, G - 1);
    int cy = clamp(int(floor((p.y + gh) / (2.0 * gh) * float(G))), 0, G - 1);
    uint c = uint(cy * G + cx);
    for (uint i = hemi[oc + c]; i < hemi[oc + c + 1u]; ++i) {
      uint o = ot + hemi[oct + i] * 9u;
      vec2 q = p - vec2(hf(o), hf(o + 1u));
      float b1 = hf(o + 2u) * q.x + hf(o + 3u) * q.y;
      float b2 = hf(o + 4u) * q.x + hf(o + 5u) * q.y;
      float b0 = 1.0 - b1 - b2;
      const float eps = -1e-5;
      if (b0 < eps || b1 < eps || b2 < eps) continue;
      b0 = max(b0, 0.0), b1 = max(b1, 0.0), b2 = max(b2, 0.0);
      float inv = 1.0 / (b0 + b1 + b2);
      if (b0 > 0.0) push(w, hemi[o + 6u], b0 * inv);
      if (b1 > 0.0) push(w, hemi[o + 7u], b1 * inv);
      if (b2 > 0.0) push(w, hemi[o + 8u], b2 * inv);
      return w;
    }
  }
  // The nearest boundary edge, among the cell's candidates (all of them outside the grid).
  uint oce = b + u_hemi_header[h + 10], ocl = b + u_hemi_header[h + 11];
  int gx = int(floor((p.x + gh) / (2.0 * gh) * float(G))), gy = int(floor((p.y + gh) / (2.0 * gh) * float(G)));
  bool in_grid = gx >= 0 && gy >= 0 && gx < G && gy < G;
  uint c = in_grid ? uint(gy * G + gx) : 0u;
  uint e0 = in_grid ? hemi[oce + c] : 0u, e1 = in_grid ? hemi[oce + c + 1u] : ne;
  float best = 1e30, best_t = 0.0;
  uint ia = 0u, ib = 0u;
  for (uint k = e0; k < e1; ++k) {
    uint e = in_grid ? hemi[ocl + k] : k;
    uint a = hemi[oe + 2u * e], bb = hemi[oe + 2u * e + 1u];
    vec2 pa = vec2(hf(op + 2u * a), hf(op + 2u * a + 1u));
    vec2 pb = vec2(hf(op + 2u * bb), hf(op + 2u * bb + 1u));
    vec2 ab = pb - pa;
    float len2 = dot(ab, ab);
    float t = len2 > 0.0 ? clamp(dot(p - pa, ab) / len2, 0.0, 1.0) : 0.0;
    vec2 cpt = pa + t * ab;
    float d2 = dot(p - cpt, p - cpt);
    if (d2 < best) best = d2, best_t = t, ia = a, ib = bb;
  }
  if (best_t < 1.0) push(w, ia, 1.0 - best_t);
  if (best_t > 0.0) push(w, ib, best_t);
  return w;
}

// LowPassBtf::view_weights: below the horizon, the horizon direction with the same azimuth.
// horizon_point() of btf/btf.cpp: below the horizon, the horizon direction with the same azimuth.
vec2 horizon_point(vec3 d) {
  float rho = sqrt(d.x * d.x + d.y * d.y);
  return rho > 1e-12 ? d.xy / rho : vec2(1.0, 0.0);
}

DirW view_weights(vec3 v) {
  if (v.z >= 0.0) return hemi_weights_at(0, disc_point(v));
  return hemi_weights_at(0, horizon_point(v));
}

// LowPassBtf::light_weights: faded from the deepest sample (cos u_fade_cos) to cos u_end_cos;
// below the horizon looked up at the horizon (same azimuth) unless the set samples lights there
// (u_lights_below).
DirW light_weights(vec3 l) {
  DirW w;
  w.count = 0;
  float len = length(l);
  if (!(len > 0.0)) return w;
  float c = l.z / len;
  if (!(c > u_end_cos)) return w;
  if (l.z > 0.0 || u_lights_below) {
    w = hemi_weights_at(1, disc_point(l));
  } else {
    w = hemi_weights_at(1, horizon_point(l));
  }
  if (c < u_fade_cos) {
    float t = (c - u_end_cos) / (u_fade_cos - u_end_cos);
    w.w *= t * t * (3.0 - 2.0 * t);
  }
  return w;
}

// LowPassBtf::texel_weights: bilinear over the K x K grid, wrapping.
void texel_axis(float c, out int i0, out int i1, out float f) {
  if (isnan(c) || isinf(c)) c = 0.0;
  float x = (c - floor(c)) * float(u_btf_k) - 0.5;
  float fl = floor(x);
  f = x - fl;
  // GLSL leaves % of negative operands undefined: wrap with floor instead.
  i0 = int(fl - float(u_btf_k) * floor(fl / float(u_btf_k)));
  i0 = clamp(i0, 0, u_btf_k - 1);
  i1 = i0 + 1 == u_btf_k ? 0 : i0 + 1;
}

vec3 btf_eval(vec2 uv, DirW vw, DirW lw) {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  float fx = 0.0, fy = 0.0;
  if (u_btf_k > 1) {
    texel_axis(uv.x, x0, x1, fx);
    texel_axis(uv.y, y0, y1, fy);
  }
  uint vstride = uint(u_btf_lights) * 3u, tstride = uint(u_btf_views) * vstride;
  vec3 sum = vec3(0.0);
  for (int k = 0; k < 4; ++k) {
    float wt = ((k & 1) == 0 ? 1.0 - fx : fx) * ((k & 2) == 0 ? 1.0 - fy : fy);
    if (!(wt > 0.0)) continue;
    int xi = (k & 1) == 0 ? x0 : x1, yi = (k & 2) == 0 ? y0 : y1;
    uint base = uint(yi * u_btf_k + xi) * tstride;
    for (int b = 0; b < vw.count; ++b) {
      uint row = base + vw.idx[b] * vstride;
      float wv = wt * vw.w[b];
      for (int c = 0; c < lw.count; ++c) {
        uint o = row + lw.idx[c] * 3u;
        sum += (wv * lw.w[c]) * vec3(btf[o], btf[o + 1u], btf[o + 2u]);
      }
    }
  }
  return sum;
}

// The BTF's response to environment light (btf/env_response.h, the CPU layout:
// env_resp[((j * K + i) * V + view) * 6 + 0..5] = A rgb, D xyz), interpolated like btf_eval.
layout(std430, binding = 7) readonly buffer EnvResp { float env_resp[]; };
uniform int u_env_response;  // 1 when EnvResp holds the scene's response (an environment or a bounce)

void env_response(vec2 uv, DirW vw, out vec3 a, out vec3 d) {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  float fx = 0.0, fy = 0.0;
  if (u_btf_k > 1) {
    texel_axis(uv.x, x0, x1, fx);
    texel_axis(uv.y, y0, y1, fy);
  }
  a = vec3(0.0), d = vec3(0.0);
  for (int k = 0; k < 4; ++k) {
    float wt = ((k & 1) == 0 ? 1.0 - fx : fx) * ((k & 2) == 0 ? 1.0 - fy : fy);
    if (!(wt > 0.0)) continue;
    int xi = (k & 1) == 0 ? x0 : x1, yi = (k & 2) == 0 ? y0 : y1;
    uint base = uint(yi * u_btf_k + xi) * uint(u_btf_views) * 6u;
    for (int b = 0; b < vw.count; ++b) {
      uint o = base + vw.idx[b] * 6u;
      float w = wt * vw.w[b];
      a += w * vec3(env_resp[o], env_resp[o + 1u], env_resp[o + 2u]);
      d += w * vec3(env_resp[o + 3u], env_resp[o + 4u], env_resp[o + 5u]);
    }
  }
}

// render/curved_horizon.h's lift_horizon: the light's angle remapped so that the curved fur's
// horizon, `lift` radians past the skin's, lands on the flat BTF's.
vec3 lift_horizon(vec3 l, float lift) {
  if (l.z >= sin(lift)) return l;  // θ ≤ 90° − Δ: unchanged
  float z = clamp(l.z, -1.0, 1.0);
  float theta = acos(z), t0 = 0.5 * kPi - lift;
  float t = theta <= 0.5 * kPi + lift ? 0.5 * (theta + t0) : theta - lift;
  float s = sqrt(max(0.0, 1.0 - z * z));
  if (!(s > 1e-6)) return vec3(sin(t), 0.0, cos(t));  // straight below: any azimuth
  float k = sin(t) / s;
  return vec3(l.x * k, l.y * k, cos(t));
}

// BtfShader::shade: view and lights in the frame z = n, x = x_axis, y = z × x, each light's
// angle lifted by the fur's curved horizon (bl.w); the environment as A · E(D), D the bent
// normal turned into world space; the bounce (render/bounce.h, bl.rgb) as A · b.
vec3 shade(vec3 p, vec3 n, vec3 x_axis, vec2 uv, vec3 v, vec4 bl) {
  vec3 bounce = bl.rgb;
  vec3 z = n, x = x_axis, y = cross(z, x);
  vec3 vl = vec3(dot(v, x), dot(v, y), dot(v, z));
  DirW vw = view_weights(vl);
  vec3 sum = vec3(0.0);
  for (int i = 0; i < u_light_count; ++i) {
    vec3 l, rad;
    light_at(i, p, l, rad);
    vec3 ll = vec3(dot(l, x), dot(l, y), dot(l, z));
    if (bl.w > 0.0) ll = lift_horizon(ll, bl.w);
    DirW lw = light_weights(ll);
    if (lw.count == 0) continue;
    float vis = shadow_visibility(i, p, z, l);
    if (vis <= 0.0) continue;
    sum += (rad * vis) * btf_eval(uv * u_uv_scale, vw, lw);
  }
  bool has_bounce = u_env_response != 0 && (bounce.x > 0.0 || bounce.y > 0.0 || bounce.z > 0.0);
  if (u_env != 0 || has_bounce) {
    vec3 a, d;
    env_response(uv * u_uv_scale, vw, a, d);
    vec3 dw = d.x * x + d.y * y + d.z * z;
    vec3 e = u_env != 0 ? env_irradiance(dot(dw, dw) > 1e-20 ? dw : z) : vec3(0.0);
    sum += a * (e + bounce) / kPi;  // BtfShader::shade's units
  }
  return sum * u_exposure;
}
#elif defined(SHADE_LAMBERT)
// LambertShader with its default albedo and ambient; the environment's irradiance replaces the
// ambient where there is one.
const float kAlbedo = 0.8, kAmbient = 0.08;
vec3 shade(vec3 p, vec3 n, vec3 x_axis, vec2 uv, vec3 v, vec4 bl) {
  vec3 c = (u_env != 0 ? env_irradiance(n) : vec3(kAmbient)) * kAlbedo + kAlbedo * bl.rgb;
  for (int i = 0; i < u_light_count; ++i) {
    vec3 l, rad;
    light_at(i, p, l, rad);
    float cos_l = dot(n, l);
    if (!(cos_l > 0.0)) continue;
    c += kAlbedo * cos_l * (rad * shadow_visibility(i, p, n, l));
  }
  return c;
}
#else
vec3 shade(vec3 p, vec3 n, vec3 x_axis, vec2 uv, vec3 v, vec4 bl) { return vec3(1.0); }
#endif
