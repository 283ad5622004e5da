// The body where no micropolygon covers it: u_body_gray counted as drawn, or nothing (alpha 0).
uniform float u_body_gray;
layout(location = 0) out vec4 o_color;
void main() { o_color = u_body_gray >= 0.0 ? vec4(vec3(u_body_gray), 1.0) : vec4(0.0); }
