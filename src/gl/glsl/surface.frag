// Per-pixel shading of the nearest surface (interpolate() and surface_pass() on the CPU): the
// interpolated normal renormalised, the x axis projected onto the tangent plane, two-sided.
in vec3 v_position;
in vec3 v_normal;
in vec3 v_x_axis;
in vec2 v_uv;
in vec4 v_bounce_lift;
layout(location = 0) out vec4 o_color;
void main() {
  vec3 n = v_normal;
  n = dot(n, n) > 1e-12 ? normalize(n) : vec3(0.0, 0.0, 1.0);
  vec3 xp = tangent_axis(v_x_axis, n);
  vec3 v = view_vector(v_position);
  // Turned over only where the triangle is seen from behind (a back face through a hole):
  // point_at() in render/surface_tile.h, the geometric normal from the position's derivatives.
  if (dot(n, v) < 0.0) {
    vec3 ng = cross(dFdx(v_position), dFdy(v_position));
    if (dot(ng, v) < 0.0) ng = -ng;
    if (dot(ng, n) < 0.0) n = -n;
  }
  o_color = vec4(shade(v_position, n, xp, v_uv, v, v_bounce_lift), 1.0);
}
