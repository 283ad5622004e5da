// The pattern pass (render/pattern_pass.h): each micropolygon as two triangles (corners 0-1-2
// and 0-2-3, the CPU's halves), 6 vertices per instance. With LAYERED all thresholds are drawn
// by one call: instance i is micropolygon i % count in layer i / count (so each layer still
// receives the micropolygons in point order). Without, one call per threshold.
layout(std430, binding = 1) readonly buffer Micros { Micro micros[]; };
uniform uint u_count;
uniform float u_thresholds[8];
uniform float u_threshold;
uniform float u_threshold_jitter;

// threshold_offset() of render/pattern_pass.h, bit for bit.
float threshold_offset(uint id, float jitter) {
  uint h = id * 747796405u + 2891336453u;
  h = ((h >> ((h >> 28u) + 4u)) ^ h) * 277803737u;
  h = (h >> 22u) ^ h;
  float u = float(h >> 8u) * (1.0 / 16777216.0);
  return -u * jitter;
}
out vec2 v_uv;
flat out ivec4 v_img;
flat out vec4 v_wl;
flat out vec3 v_tint;
flat out float v_threshold;

const int kCorner[6] = int[6](0, 1, 2, 0, 2, 3);
const vec2 kCornerUv[4] = vec2[4](vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(1.0, 1.0), vec2(0.0, 1.0));

void main() {
#ifdef LAYERED
  uint id = uint(gl_InstanceID) % u_count;
  int layer = gl_InstanceID / int(u_count);
  gl_Layer = layer;
  v_threshold = u_thresholds[layer];
#else
  uint id = uint(gl_InstanceID);
  v_threshold = u_threshold;
#endif
  if (u_threshold_jitter > 0.0)
    v_threshold = clamp(v_threshold + threshold_offset(id, u_threshold_jitter), 1e-3, 1.0);
  Micro m = micros[id];
  int k = kCorner[gl_VertexID];
  v_uv = kCornerUv[k];
  v_img = m.img;
  v_wl = m.wl;
  v_tint = m.tint.rgb;
  // Culled: outside the clip volume, so nothing is rasterised.
  gl_Position = m.img.w == 0 ? vec4(2.0, 2.0, 2.0, 1.0) : u_view_proj * vec4(m.c[k].xyz, 1.0);
}
