#include <pelt/render/shaders.h>

#include <pelt/render/shadow_map.h>

namespace pelt {

std::vector<Light> make_lights(const std::vector<LightDesc>& descs) {
  std::vector<Light> out;
  for (const LightDesc& d : descs) {
    if (d.type == LightType::Environment) continue;
    Light l;
    l.type = d.type;
    l.direction = normalize_or(d.direction, Vec3(0, 0, 1));
    l.position = d.position;
    l.color = d.color;
    out.push_back(l);
  }
  return out;
}

Vec3 LambertShader::shade_tracked(const ShadePoint& sp, const Vec3&, uint32_t& shadow_state) const {
  Vec3 c = (env_ ? env_->irradiance(sp.n) : Vec3(ambient_)) * albedo_ + albedo_ * sp.bounce;
  shadow_state = 0;
  for (size_t i = 0; i < lights_.size(); ++i) {
    const Light& light = lights_[i];
    Vec3 l, radiance;
    light.at(sp.p, l, radiance);
    const float cos_l = glm::dot(sp.n, l);
    if (!(cos_l > 0)) continue;
    if (light.shadow) {
      const ShadowMap::Sample vis = light.shadow->sample(sp.p, sp.n, l);
      shadow_state |= shadow_state_bits(int(i), vis.body);
      radiance *= fur_shadows_ ? vis.value() : vis.body;
    }
    c += albedo_ * cos_l * radiance;
  }
  return c;
}

}  // namespace pelt
