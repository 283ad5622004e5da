// Shared by every pelt GL program: the camera, the scene's buffers, and small math helpers that
// mirror include/pelt/core/math.h.

const float kPi = 3.14159265358979;

// Camera (include/pelt/raster/camera.h). Screen pixels are counted from the top-left corner as on
// the CPU; GL framebuffer rows from the bottom, so row = height - 1 - y.
uniform mat4 u_view_proj;
uniform vec3 u_eye;
uniform vec3 u_forward;
uniform vec3 u_right;
uniform int u_ortho;
uniform ivec2 u_size;
uniform float u_near;
uniform float u_far;
uniform float u_tan_half_fov;
uniform float u_ortho_height;

// Unit vector from p toward the viewer (Camera::view_vector).
vec3 view_vector(vec3 p) {
  if (u_ortho != 0) return -u_forward;
  vec3 d = u_eye - p;
  float l2 = dot(d, d);
  return l2 > 1e-12 ? d / sqrt(l2) : -u_forward;
}

// Duff et al. 2017, as orthonormal_basis() on the CPU.
void orthonormal_basis(vec3 n, out vec3 t, out vec3 b) {
  float sgn = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (sgn + n.z);
  float bb = n.x * n.y * a;
  t = vec3(1.0 + sgn * n.x * n.x * a, sgn * bb, -sgn * n.x);
  b = vec3(bb, sgn + n.y * n.y * a, -n.y);
}

// The BTF frame's first axis, as tangent_axis() on the CPU (docs/design.md, "Frames"): t projected
// onto the tangent plane of the unit normal n, normalised; where t is (nearly) parallel to n, the
// first axis of orthonormal_basis(n).
vec3 tangent_axis(vec3 t, vec3 n) {
  vec3 x = t - dot(t, n) * n;
  if (dot(x, x) < 1e-10) {
    vec3 b;
    orthonormal_basis(n, x, b);
  }
  return normalize(x);
}

// The per-point inputs (sampling/surface_points.h): position + u, normal + v, tilt.
struct Point {
  vec4 p_u;
  vec4 n_v;
  vec4 t;  // w: the size scale (SurfacePoints::scale)
  vec4 c;  // rgb: the point's tint (SurfacePoints::tint)
  vec4 b;  // rgb: the bounce at the point (ShadePoint::bounce), w: its horizon_lift
};
layout(std430, binding = 0) readonly buffer Points { Point points[]; };

// One micropolygon as the build pass leaves it for the pattern pass: corners c (c[1].w holds the
// first creation rule's weight); img.xyz its images, img.w their number (0: culled); wl.xyz
// their weights, wl.w the mip level; tint.rgb the per-image tint.
struct Micro {
  vec4 c[4];
  ivec4 img;
  vec4 wl;
  vec4 tint;
};
