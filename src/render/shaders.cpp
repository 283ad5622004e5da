#include <pelt/render/shaders.h>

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

Vec3 LambertShader::shade(const ShadePoint& sp, const Vec3&) const {
  Vec3 c = env_ ? albedo_ * env_->irradiance(sp.n) : Vec3(ambient_ * albedo_);
  for (const Light& light : lights_) {
    Vec3 l, radiance;
    light.at(sp.p, l, radiance);
    c += albedo_ * std::max(0.0f, glm::dot(sp.n, l)) * radiance;
  }
  return c;
}

}  // namespace pelt
