// The K layers averaged (pattern_raster.h's resolve): the mean colour of the layers that drew,
// coverage = the fraction that drew.
layout(binding = 0) uniform sampler2DArray u_layers;
uniform int u_layer_count;
layout(location = 0) out vec4 o_pattern;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec3 sum = vec3(0.0);
  int drew = 0;
  for (int k = 0; k < u_layer_count; ++k) {
    vec4 c = texelFetch(u_layers, ivec3(p, k), 0);
    if (c.a > 0.0) {
      sum += c.rgb;
      drew++;
    }
  }
  o_pattern = vec4(drew > 0 ? sum / float(drew) : vec3(0.0), float(drew) / float(u_layer_count));
}
