#pragma once
// Surface shaders for the surface pass.

#include <pelt/render/environment.h>
#include <pelt/render/lights.h>
#include <pelt/render/surface_pass.h>

#include <vector>

namespace pelt {

// Diffuse white: the bare mesh, used when a scene has no BTF and no unit. Without an
// environment a fixed ambient (albedo · ambient) stands in for it; with one (borrowed), the
// environment's cosine-weighted irradiance replaces the ambient: albedo · E(n).
class LambertShader final : public SurfaceShader {
 public:
  explicit LambertShader(std::vector<Light> lights, float albedo = 0.8f, float ambient = 0.08f,
                         const Environment* environment = nullptr)
      : lights_(std::move(lights)), albedo_(albedo), ambient_(ambient), env_(environment) {}
  Vec3 shade(const ShadePoint& sp, const Vec3& v) const override {
    uint32_t s;
    return shade_tracked(sp, v, s);
  }
  Vec3 shade_tracked(const ShadePoint& sp, const Vec3& v, uint32_t& shadow_state) const override;
  // Whether the shadow maps' fur opacity (render/fur_shadow.h) dims the lights too (the default),
  // or the body's shadow alone (the bounce's emitters: render/bounce.h).
  void set_fur_shadows(bool on) { fur_shadows_ = on; }

 private:
  std::vector<Light> lights_;
  float albedo_, ambient_;
  const Environment* env_;
  bool fur_shadows_ = true;
};

// Constant white: the surface layer when a scene has a unit but no BTF, so the final image is
// the pattern alone (the paper's figure 5 b, c). Lit by nothing: neither the lights nor an
// environment change it.
class WhiteShader final : public SurfaceShader {
 public:
  Vec3 shade(const ShadePoint&, const Vec3&) const override { return Vec3(1); }
};

}  // namespace pelt
