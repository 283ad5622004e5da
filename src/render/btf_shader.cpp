#include <pelt/render/btf_shader.h>

#include <pelt/render/shadow_map.h>

namespace pelt {

Vec3 BtfShader::shade_tracked(const ShadePoint& sp, const Vec3& v, uint32_t& shadow_state) const {
  const Vec3 z = sp.n, x = sp.x_axis, y = glm::cross(z, x);
  // The view and texel weights only once a light reaches the point (or for the environment):
  // about a third of the points face away from every light, and the view lookup costs as much as
  // a light's.
  DirWeights vw;
  TexelWeights tw;
  bool looked_up = false;
  Vec3 sum(0);
  shadow_state = 0;
  for (size_t i = 0; i < lights_.size(); ++i) {
    const Light& light = lights_[i];
    Vec3 l, radiance;
    light.at(sp.p, l, radiance);
    Vec3 ll(glm::dot(l, x), glm::dot(l, y), glm::dot(l, z));
    // The fur on a curved body sees the light past the skin's horizon (ShadePoint::horizon_lift).
    if (sp.horizon_lift > 0) ll = lift_horizon(ll, sp.horizon_lift);
    const DirWeights lw = btf_.light_weights(ll);
    if (lw.count == 0) continue;
    if (light.shadow) {
      const ShadowMap::Sample vis = light.shadow->sample(sp.p, sp.n, l);
      shadow_state |= shadow_state_bits(int(i), vis.body);
      if (vis.body <= 0) continue;
      radiance *= vis.value();
    }
    if (!looked_up) {
      const Vec3 vl(glm::dot(v, x), glm::dot(v, y), glm::dot(v, z));
      vw = btf_.view_weights(vl);
      tw = btf_.texel_weights(sp.uv * uv_scale_);
      looked_up = true;
    }
    sum += radiance * btf_.eval(tw, vw, lw);
  }
  // The bounce (render/bounce.h) is, like the environment, a radiance arriving from around the
  // normal: the BTF's response to it is A · b / π, with A that of a uniform environment.
  const bool bounce = response_ && (sp.bounce.x > 0 || sp.bounce.y > 0 || sp.bounce.z > 0);
  if (env_ || bounce) {
    if (!looked_up) {
      const Vec3 vl(glm::dot(v, x), glm::dot(v, y), glm::dot(v, z));
      vw = btf_.view_weights(vl);
      tw = btf_.texel_weights(sp.uv * uv_scale_);
    }
    Vec3 a, d;
    response_->eval(tw, vw, a, d);
    // The bent normal in world space (the normal itself where the texel sends nothing).
    const Vec3 dw = d.x * x + d.y * y + d.z * z;
    // Units: a directional light of colour 1 is an irradiance of π (it lights a white Lambertian
    // surface to cos θ), an environment's colour is radiance (a constant c lights that surface to
    // c, as LambertShader has it and as the references' Cycles world does). Radiance c over dω is
    // then a directional light of colour c dω / π, so the response to it is A · E / π.
    const Vec3 e = env_ ? env_->irradiance(glm::dot(dw, dw) > 1e-20f ? dw : z) : Vec3(0);
    sum += a * (e + sp.bounce) * (1.0f / kPi);
  }
  return sum * exposure_;
}

}  // namespace pelt
