#pragma once
// The low-pass BTF as a surface shader (§3, §4.5): at each point, the view and every light are
// expressed in the local frame z = n, x = the tilt direction projected onto the tangent plane,
// y = z × x (docs/design.md, "Frames"), and the BTF is looked up by (uv, view, light). The BTF's values are
// the radiance the material sends toward the view under a unit light from that direction (measured sets
// include the cosine and self-shadowing), so the result is their sum weighted by each light's radiance,
// scaled by `exposure`. With an environment, each point also gets the BTF's response to it: A · E(D), A and D
// from btf/env_response.h interpolated with the view and texel weights of the lookup, E the environment's
// cosine-filtered radiance at D turned into world space (exact for a constant environment; docs/btf.md,
// "Environment light").

#include <pelt/btf/btf.h>
#include <pelt/btf/env_response.h>
#include <pelt/render/curved_horizon.h>
#include <pelt/render/environment.h>
#include <pelt/render/lights.h>
#include <pelt/render/surface_pass.h>

#include <filesystem>

namespace pelt {

// The scene file's "btf" section (docs/scene.md).
struct BtfDesc {
  std::filesystem::path path;  // a .pbtf file; empty = no BTF pass (white shading)
  float offset = 0.0f;         // offset surface distance, fraction of the model's length
  float uv_scale = 1.0f;       // texture repeats per unit of mesh uv
  // 1: shade every pixel; 2: once per 2x2 block on one smooth piece of surface; 4 (8): on a 4
  // (8)-pixel lattice, interpolated over cells on one smooth piece.
  int shading_rate = 8;
  // How far below the horizon a light still reaches the fur (LowPassBtf::set_light_below_horizon_deg).
  float below_horizon_deg = 20.0f;
  // The fur's horizon opened by the body's curvature (render/curved_horizon.h).
  bool curved_horizon = true;
};

class BtfShader final : public SurfaceShader {
 public:
  // `environment` (borrowed) adds the environment light, `response` (borrowed) the BTF's response
  // to it and to the bounce (ShadePoint::bounce); an environment without a response is ignored.
  BtfShader(const LowPassBtf& btf, std::vector<Light> lights, float uv_scale, float exposure,
            const Environment* environment = nullptr, const BtfEnvResponse* response = nullptr)
      : btf_(btf),
        lights_(std::move(lights)),
        uv_scale_(uv_scale),
        exposure_(exposure),
        env_(environment && response ? environment : nullptr),
        response_(response) {}
  Vec3 shade(const ShadePoint& sp, const Vec3& v) const override {
    uint32_t s;
    return shade_tracked(sp, v, s);
  }
  // Each light's contribution scaled by its shadow map's visibility at sp (render/shadow_map.h).
  Vec3 shade_tracked(const ShadePoint& sp, const Vec3& v, uint32_t& shadow_state) const override;

 private:
  const LowPassBtf& btf_;
  std::vector<Light> lights_;
  float uv_scale_, exposure_;
  const Environment* env_;
  const BtfEnvResponse* response_;
};

}  // namespace pelt
