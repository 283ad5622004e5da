// The surface pass (render/surface_pass.h): the (offset) mesh with its shading inputs.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_x_axis;
layout(location = 3) in vec2 a_uv;
layout(location = 4) in vec4 a_bounce_lift;  // ShadePoint::bounce, horizon_lift
out vec3 v_position;
out vec3 v_normal;
out vec3 v_x_axis;
out vec2 v_uv;
out vec4 v_bounce_lift;
invariant gl_Position;  // the depth-only pass (body.vert) must give the same depths
void main() {
  v_position = a_position;
  v_normal = a_normal;
  v_x_axis = a_x_axis;
  v_uv = a_uv;
  v_bounce_lift = a_bounce_lift;
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
