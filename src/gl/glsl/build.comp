// Micropolygon creation on the GPU (render/micropolygons.cpp build_micropolygons), one
// invocation per surface point: culling, the two creation rules with their blend band
// (micropolygon_frame), the unit's view selection (material/view_select.cpp), the mip level, and
// for per-image compositing the tint (render/composite.cpp per_image_tints).
layout(local_size_x = 64) in;

layout(std430, binding = 1) writeonly buffer Micros { Micro micros[]; };
// The unit's views: direction in the tilt frame (r, s, t) and θ; by_theta: indices sorted by θ.
layout(std430, binding = 2) readonly buffer Views { vec4 views[]; };
layout(std430, binding = 3) readonly buffer ByTheta { int by_theta[]; };
// Per view, its root's v (the base anchor's).
layout(std430, binding = 8) readonly buffer Roots { float view_root_v[]; };
layout(binding = 0, offset = 0) uniform atomic_uint c_kept;
layout(binding = 0, offset = 4) uniform atomic_uint c_at_point;

uniform uint u_count;
uniform float u_height, u_width, u_switch, u_blend;
uniform int u_anchor_base;
uniform int u_cull;
uniform float u_cull_min_cos;
uniform vec2 u_image_size;
uniform float u_strand_texels;  // MicropolygonParams::strand_texels
uniform float u_max_sharpen;    // MicropolygonParams::max_sharpen
uniform int u_view_count;
uniform int u_anisotropic;
uniform int u_blend_views;
uniform int u_per_image;
uniform float u_depth_tolerance;
layout(binding = 1) uniform sampler2D u_surface;
layout(binding = 2) uniform sampler2D u_surface_depth;

vec3 perpendicular(vec3 v, vec3 hint) {
  vec3 p = hint - dot(hint, v) * v;
  if (dot(p, p) > 1e-8) return normalize(p);
  vec3 t, b;
  orthonormal_basis(v, t, b);
  return t;
}

// micropolygon_frame(): pv (vertical edge), ph (horizontal edge), weight of the first rule.
void micropolygon_frame(vec3 n, vec3 t, vec3 v, float L, float W, out vec3 pv_out, out vec3 ph_out,
                        out float w1_out) {
  float cos_a = clamp(dot(t, v), -1.0, 1.0);
  float sin_a = sqrt(max(0.0, 1.0 - cos_a * cos_a));
  float sin_switch = sin(u_switch), sin_full = sin(min(u_switch + u_blend, kPi / 2.0));
  float w1 = 1.0;
  if (sin_a <= sin_switch) {
    w1 = 0.0;
  } else if (sin_a < sin_full) {
    float s = (asin(sin_a) - u_switch) / max(u_blend, 1e-6);
    w1 = s * s * (3.0 - 2.0 * s);
  }
  vec3 pv1 = vec3(0.0), pv2 = vec3(0.0);
  if (w1 > 0.0) pv1 = t * (L / sin_a);
  if (w1 < 1.0) {
    vec3 nv = cross(n, v);
    vec3 ph2 = dot(nv, nv) > 1e-10 ? normalize(nv) : perpendicular(v, u_right);
    pv2 = L * cross(v, ph2);
  }
  vec3 pv = w1 * pv1 + (1.0 - w1) * pv2;
  vec3 apparent = pv - dot(pv, v) * v;
  float alen = length(apparent);
  if (alen < 1e-6 * L) {
    pv = w1 < 1.0 ? pv2 : L * cross(v, perpendicular(v, u_right));
  } else if (w1 < 1.0) {
    pv *= L / alen;
  }
  vec3 pvv = cross(pv, v);
  vec3 ph = dot(pvv, pvv) > 1e-12 * L * L ? normalize(pvv) : perpendicular(v, u_right);
  pv_out = pv;
  ph_out = ph * W;
  w1_out = w1;
}

// make_tilt_frame() and view_angles() (material/view_select.cpp); fallback axis (1, 0, 0).
void view_angles(vec3 t, vec3 n, vec3 v, out float theta, out float phi) {
  vec3 r = n - dot(n, t) * t;
  if (dot(r, r) < 1e-8) r = vec3(1.0, 0.0, 0.0) - t.x * t;
  if (dot(r, r) < 1e-8) {
    vec3 b;
    orthonormal_basis(t, r, b);
  }
  r = normalize(r);
  vec3 s = cross(t, r);
  float x = dot(v, r), y = dot(v, s), z = dot(v, t);
  theta = atan(sqrt(x * x + y * y), z);
  phi = 0.0;
  if (x * x + y * y > 1e-14) {
    phi = atan(y, x);
    if (phi < 0.0) phi += 2.0 * kPi;
    if (phi >= 2.0 * kPi) phi = 0.0;
  }
}

vec3 unit_direction(float theta, float phi) {
  float st = sin(theta);
  return vec3(st * cos(phi), st * sin(phi), cos(theta));
}

// select_view / blend_views: up to three (image, weight) pairs, heaviest first.
void choose_views(float theta, float phi, out ivec3 img, out vec3 w, out int count) {
  img = ivec3(0);
  w = vec3(1.0, 0.0, 0.0);
  count = 1;
  if (u_blend_views == 0 || u_view_count == 1) {
    int best = 0;
    if (u_anisotropic == 0) {
      float bd = abs(views[0].w - theta);
      for (int i = 1; i < u_view_count; ++i) {
        float d = abs(views[i].w - theta);
        if (d < bd) bd = d, best = i;
      }
    } else {
      vec3 d = unit_direction(theta, phi);
      float bd = dot(d, views[0].xyz);
      for (int i = 1; i < u_view_count; ++i) {
        float x = dot(d, views[i].xyz);
        if (x > bd) bd = x, best = i;
      }
    }
    img.x = best;
    return;
  }
  if (u_anisotropic == 0) {
    int n = u_view_count;
    if (!(theta > views[by_theta[0]].w)) {
      img.x = by_theta[0];
      return;
    }
    if (theta >= views[by_theta[n - 1]].w) {
      img.x = by_theta[n - 1];
      return;
    }
    // th(k - 1) < theta <= th(k), the θ values read once each.
    int k = 1;
    float t0 = views[by_theta[0]].w, t1 = views[by_theta[1]].w;
    while (t1 < theta) {
      ++k;
      t0 = t1;
      t1 = views[by_theta[k]].w;
    }
    if (t1 == theta) {
      img.x = by_theta[k];
      return;
    }
    float f = (theta - t0) / (t1 - t0);
    float wa = 1.0 - f, wb = f;
    count = 2;
    if (wa >= wb) {
      img.xy = ivec2(by_theta[k - 1], by_theta[k]);
      w.xy = vec2(wa, wb);
    } else {
      img.xy = ivec2(by_theta[k], by_theta[k - 1]);
      w.xy = vec2(wb, wa);
    }
    return;
  }
  vec3 d = unit_direction(theta, phi);
  int idx[4] = int[4](-1, -1, -1, -1);
  float dist[4] = float[4](2.0, 2.0, 2.0, 2.0);
  for (int i = 0; i < u_view_count; ++i) {
    float c = length(d - views[i].xyz);
    if (idx[3] >= 0 && !(c < dist[3])) continue;
    int k = 3;
    while (k > 0 && (idx[k - 1] < 0 || c < dist[k - 1])) {
      dist[k] = dist[k - 1], idx[k] = idx[k - 1];
      --k;
    }
    dist[k] = c, idx[k] = i;
  }
  if (dist[0] < 1e-5 || idx[1] < 0) {
    img.x = idx[0];
    return;
  }
  float cut = idx[3] >= 0 ? dist[3] : 2.0;
  float ww[3];
  float sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    ww[k] = idx[k] >= 0 ? max(0.0, 1.0 / dist[k] - 1.0 / cut) : 0.0;
    sum += ww[k];
  }
  if (!(sum > 0.0)) {
    int n = 0;
    for (int k = 0; k < 3; ++k) n += idx[k] >= 0 ? 1 : 0;
    for (int k = 0; k < 3; ++k) ww[k] = idx[k] >= 0 ? 1.0 / float(n) : 0.0;
    sum = 1.0;
  }
  count = 0;
  for (int k = 0; k < 3; ++k) {
    if (ww[k] > 0.0) {
      img[count] = idx[k];
      w[count] = ww[k] / sum;
      count++;
    }
  }
  float total = 0.0;
  for (int k = 0; k < count; ++k) total += w[k];
  for (int k = 0; k < count; ++k) w[k] /= total;
}

float linear_depth(float z) {
  if (u_ortho != 0) return u_near + z * (u_far - u_near);
  float zn = 2.0 * z - 1.0;
  return 2.0 * u_near * u_far / (u_far + u_near - zn * (u_far - u_near));
}

// per_image_tints(): the surface layer at the point's projection where the point is visible
// there, else the shading computed at the point itself.
vec3 tint_at(vec3 p, vec3 n, vec3 t, vec2 uv, vec4 bl) {
  vec4 c = u_view_proj * vec4(p, 1.0);
  if (c.w > 0.0) {
    float iw = 1.0 / c.w;
    float sx = (c.x * iw * 0.5 + 0.5) * float(u_size.x), sy = (0.5 - c.y * iw * 0.5) * float(u_size.y);
    float sz = c.z * iw * 0.5 + 0.5;
    int x = int(floor(sx)), y = int(floor(sy));
    if (x >= 0 && y >= 0 && x < u_size.x && y < u_size.y) {
      ivec2 texel = ivec2(x, u_size.y - 1 - y);
      vec4 s = texelFetch(u_surface, texel, 0);
      if (s.a > 0.0) {
        float zl = texelFetch(u_surface_depth, texel, 0).r;
        if (abs(linear_depth(zl) - linear_depth(sz)) <= u_depth_tolerance) return s.rgb;
      }
    }
  }
  atomicCounterIncrement(c_at_point);
  return shade(p, n, tangent_axis(t, n), uv, view_vector(p), bl);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= u_count) return;
  Point P = points[i];
  vec3 p = P.p_u.xyz, n = P.n_v.xyz, t = P.t.xyz;
  vec3 v = view_vector(p);
  Micro m;
  m.img = ivec4(0);
  m.wl = vec4(0.0);
  m.tint = vec4(1.0);
  if (u_cull != 0 && dot(n, v) < u_cull_min_cos) {
    for (int k = 0; k < 4; ++k) m.c[k] = vec4(0.0);
    micros[i] = m;
    return;
  }
  vec3 pv, ph;
  float w1;
  float height = u_height * P.t.w;
  micropolygon_frame(n, t, v, height, u_width * P.t.w, pv, ph, w1);
  float theta, phi;
  view_angles(t, n, v, theta, phi);
  ivec3 img;
  vec3 w;
  int count;
  choose_views(theta, phi, img, w, count);
  m.img = ivec4(img, count);
  // The root of the heaviest view drawn (build_micropolygons).
  float v0 = u_anchor_base == 0 ? -0.5 : -view_root_v[img.x];
  vec3 base = p + v0 * pv - 0.5 * ph;
  m.c[0] = vec4(base, 1.0);
  m.c[1] = vec4(base + ph, w1);  // w: the first rule's weight (for read-back; drawing uses xyz)
  m.c[2] = vec4(base + ph + pv, 1.0);
  m.c[3] = vec4(base + pv, 1.0);
  float depth = u_ortho != 0 ? 1.0 : max(1e-6, dot(p - u_eye, u_forward));
  float px = u_ortho != 0 ? u_ortho_height / float(u_size.y) : 2.0 * depth * u_tan_half_fov / float(u_size.y);
  float h_px = height / px, w_px = length(ph) / px;
  float lod = max(0.0, max(log2(u_image_size.y / max(h_px, 1e-3)), log2(u_image_size.x / max(w_px, 1e-3))));
  // micropolygon_lod: the strand rule (u_strand_texels > 0) or the footprint's level.
  if (u_strand_texels > 0.0) {
    float strand_level = u_strand_texels > 1.0 ? log2(u_strand_texels) : 0.0;
    lod = min(lod, max(strand_level, lod - u_max_sharpen));
  }
  m.wl = vec4(w, lod);
  m.tint = vec4(P.c.rgb, 1.0);
  if (u_per_image != 0) m.tint.rgb *= tint_at(p, n, t, vec2(P.p_u.w, P.n_v.w), P.b);
  atomicCounterIncrement(c_kept);
  micros[i] = m;
}
