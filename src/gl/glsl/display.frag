// The final image on screen (the viewer): linear RGBA over the window's background, encoded
// with the sRGB transfer as PNG files are.
layout(binding = 0) uniform sampler2D u_image;
uniform vec3 u_backdrop;
layout(location = 0) out vec4 o_color;
float srgb(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}
void main() {
  vec4 c = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0);
  vec3 rgb = c.rgb * c.a + u_backdrop * (1.0 - c.a);
  o_color = vec4(srgb(rgb.r), srgb(rgb.g), srgb(rgb.b), 1.0);
}
