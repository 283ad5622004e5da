// The depth prepass into the threshold layers: with LAYERED, instance k draws into layer k (one
// call fills every layer); without, the framebuffer holds the one layer being drawn.
layout(location = 0) in vec3 a_position;
invariant gl_Position;  // the same depths as surface.vert
void main() {
#ifdef LAYERED
  gl_Layer = gl_InstanceID;
#endif
  gl_Position = u_view_proj * vec4(a_position, 1.0);
}
