// Environment light (render/environment.h) through the Lambert and BTF shaders.
#include <pelt/btf/env_response.h>
#include <pelt/core/rng.h>
#include <pelt/render/btf_shader.h>
#include <pelt/render/environment.h>
#include <pelt/render/shaders.h>

#include <gtest/gtest.h>

#include <cmath>

namespace pelt {
namespace {

LightDesc constant_env(const Vec3& c) {
  LightDesc d;
  d.type = LightType::Environment;
  d.environment = EnvironmentKind::Constant;
  d.color = c;
  return d;
}

// Unit directions spread over the sphere (a Fibonacci lattice).
std::vector<Vec3> sphere_dirs(int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const float z = 1 - 2 * (float(i) + 0.5f) / float(n), r = std::sqrt(1 - z * z);
    const float a = float(i) * 2.39996323f;
    out.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return out;
}

}  // namespace

// The white furnace: a Lambert sphere of albedo ρ under a constant environment of radiance 1
// reflects ρ at every normal.
TEST(Environment, WhiteFurnaceLambertGivesItsAlbedoEverywhere) {
  const Environment env({constant_env(Vec3(1))}, {nullptr}, Vec3(0, 1, 0));
  const LambertShader shader({}, 0.7f, 0.08f, &env);
  for (const Vec3& n : sphere_dirs(200)) {
    ShadePoint sp;
    sp.n = n, sp.x_axis = tangent_axis(Vec3(1, 0, 0), n);
    const Vec3 c = shader.shade(sp, n);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], 0.7f, 1e-5f) << n.x << " " << n.y << " " << n.z;
  }
}

TEST(Environment, WithoutAnEnvironmentLambertKeepsItsAmbient) {
  const LambertShader shader({}, 0.8f, 0.08f);
  ShadePoint sp;
  sp.n = Vec3(0, 0, 1), sp.x_axis = Vec3(1, 0, 0);
  EXPECT_FLOAT_EQ(shader.shade(sp, sp.n).x, 0.8f * 0.08f);
}

TEST(Environment, SkyIrradianceMatchesItsIntegrals) {
  // L = h + (z − h)·t above the horizon (t = d·up), g below: straight up E = h + 2/3 (z − h),
  // straight down E = g, and sideways half sky, half ground: E = (h + (z − h)·4/(3π) + g) / 2,
  // 4 / (3π) being the cosine-weighted mean of t over the sky half of the lobe.
  LightDesc d;
  d.type = LightType::Environment;
  d.environment = EnvironmentKind::Sky;
  d.zenith = Vec3(0.2f, 0.4f, 1.0f), d.horizon = Vec3(0.8f, 0.8f, 0.9f), d.ground = Vec3(0.1f, 0.08f, 0.05f);
  d.intensity = 2.0f;
  const Vec3 up = glm::normalize(Vec3(0, 1, 0.2f));
  const Environment env({d}, {nullptr}, up);
  const Vec3 top = 2.0f * (d.horizon + (d.zenith - d.horizon) * (2.0f / 3.0f));
  const Vec3 side =
      2.0f * (0.5f * (d.horizon + (d.zenith - d.horizon) * (4.0f / (3.0f * kPi))) + 0.5f * d.ground);
  const Vec3 across = glm::normalize(glm::cross(up, Vec3(1, 0, 0)));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(env.irradiance(up)[k], top[k], 0.02f * top[k]);
    EXPECT_NEAR(env.irradiance(-up)[k], 2.0f * d.ground[k], 1e-4f);
    EXPECT_NEAR(env.irradiance(across)[k], side[k], 0.03f * side[k]);
  }
  EXPECT_NEAR(env.radiance(up).z, 2.0f * d.zenith.z, 1e-5f);
  EXPECT_NEAR(env.radiance(-up).x, 2.0f * d.ground.x, 1e-6f);
}

TEST(Environment, ImageMappingAndRotation) {
  // A 64 x 32 image, black but for a bright patch at the image's centre (u = v = 0.5): the
  // horizon behind the object, −z for the default up.
  Image img(64, 32, 3, 0.0f);
  for (int y = 14; y < 18; ++y)
    for (int x = 30; x < 34; ++x) img.at(x, y, 0) = img.at(x, y, 1) = img.at(x, y, 2) = 50.0f;
  LightDesc d;
  d.type = LightType::Environment;
  d.environment = EnvironmentKind::Image;
  d.image = "patch.hdr";
  const Environment env({d}, {&img}, Vec3(0, 1, 0));
  EXPECT_GT(env.radiance(Vec3(0, 0, -1)).x, 40.0f);
  EXPECT_EQ(env.radiance(Vec3(0, 0, 1)).x, 0.0f);
  EXPECT_GT(env.irradiance(Vec3(0, 0, -1)).x, 10 * env.irradiance(Vec3(0, 0, 1)).x + 0.1f);
  // Turned by 90° counter-clockwise seen from above (+z toward +x): −z goes to −x.
  d.rotation_deg = 90;
  const Environment turned({d}, {&img}, Vec3(0, 1, 0));
  EXPECT_GT(turned.radiance(Vec3(-1, 0, 0)).x, 40.0f);
  EXPECT_EQ(turned.radiance(Vec3(0, 0, -1)).x, 0.0f);
  EXPECT_NEAR(turned.irradiance(Vec3(-1, 0, 0)).x, env.irradiance(Vec3(0, 0, -1)).x,
              0.02f * env.irradiance(Vec3(0, 0, -1)).x);
  // The patch's energy is kept by the prefilter: a constant image of the patch's mean gives the
  // same mean irradiance over the sphere.
  double mean = 0;
  for (const Vec3& n : sphere_dirs(400)) mean += env.irradiance(n).x;
  double wsum = 0, lsum = 0;
  for (int y = 0; y < 32; ++y) {
    const double w = std::sin(kPi * (y + 0.5) / 32);
    for (int x = 0; x < 64; ++x) wsum += w, lsum += w * img.at(x, y, 0);
  }
  EXPECT_NEAR(mean / 400, lsum / wsum, 0.05 * lsum / wsum);
}

// For a constant environment the BTF shader's A · E / π equals the BTF integrated over every light
// direction: many directional lights of colour L dω / π (radiance L over dω: a directional light
// of colour 1 is an irradiance of π) give the same picture.
TEST(Environment, BtfShaderUnderAConstantEnvironmentEqualsTheHemisphereOfLights) {
  LowPassBtf b(ubo2003_directions(), ubo2003_directions(), 2);
  Rng rng(5);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i)
      for (int v = 0; v < b.view_count(); ++v)
        for (int l = 0; l < b.light_count(); ++l) {
          const Vec3 ld = b.lights()[size_t(l)].vector(), vd = b.views()[size_t(v)].vector();
          const float lobe =
              0.3f * ld.z + std::pow(std::max(0.0f, glm::dot(ld, Vec3(-vd.x, -vd.y, vd.z))), 8.0f);
          b.set_sample(i, j, v, l,
                       Vec3(lobe * (0.5f + 0.5f * rng.uniform()), lobe * 0.6f, lobe * (0.3f + 0.2f * i)));
        }
  const BtfEnvResponse resp(b);
  const Vec3 L(0.3f, 0.5f, 0.8f);
  const Environment env({constant_env(L)}, {nullptr}, Vec3(0, 1, 0));
  // The lights: a (θ, φ) midpoint grid over the point's hemisphere, each of radiance L dω.
  const Vec3 n = glm::normalize(Vec3(0.2f, 0.9f, 0.3f)), xa = tangent_axis(Vec3(1, 0, 0), n),
             ya = glm::cross(n, xa);
  std::vector<Light> lights;
  constexpr int kT = 90, kP = 180;
  for (int t = 0; t < kT; ++t) {
    const float th = (float(t) + 0.5f) / kT * kPi / 2;
    for (int p = 0; p < kP; ++p) {
      const float ph = (float(p) + 0.5f) / kP * 2 * kPi;
      Light li;
      li.direction = std::sin(th) * std::cos(ph) * xa + std::sin(th) * std::sin(ph) * ya + std::cos(th) * n;
      li.color = L * (std::sin(th) * (kPi / 2 / kT) * (2 * kPi / kP) / kPi);
      lights.push_back(li);
    }
  }
  const BtfShader by_env(b, {}, 1.0f, 1.0f, &env, &resp), by_lights(b, lights, 1.0f, 1.0f);
  for (const Vec3& v0 : sphere_dirs(24)) {
    const Vec3 v = glm::dot(v0, n) < 0.05f ? glm::normalize(v0 + 1.1f * n) : v0;
    ShadePoint sp;
    sp.p = Vec3(0), sp.n = n, sp.x_axis = xa, sp.uv = Vec2(0.1f + 0.3f * v.x, 0.7f);
    const Vec3 e = by_env.shade(sp, v), l = by_lights.shade(sp, v);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[k], l[k], 0.01f * l[k] + 1e-5f) << "view " << v.x << " " << v.y;
  }
}

}  // namespace pelt

namespace pelt {
// The BTF's white furnace: a Lambertian BTF (albedo · cos θ under a directional light of colour 1)
// under a constant environment of radiance 1 sends its albedo, as LambertShader does, from
// every view: the units of the environment and of the lights agree.
TEST(Environment, WhiteFurnaceLambertianBtfGivesItsAlbedo) {
  LowPassBtf b(ubo2003_directions(), ubo2003_directions(), 1);
  const float albedo = 0.7f;
  for (int v = 0; v < b.view_count(); ++v)
    for (int l = 0; l < b.light_count(); ++l)
      b.set_sample(0, 0, v, l, Vec3(albedo * b.lights()[size_t(l)].vector().z));
  const BtfEnvResponse resp(b);
  const Environment env({constant_env(Vec3(1))}, {nullptr}, Vec3(0, 1, 0));
  const BtfShader shader(b, {}, 1.0f, 1.0f, &env, &resp);
  const Vec3 n(0, 0, 1);
  for (const Vec3& v0 : sphere_dirs(16)) {
    if (v0.z < 0.1f) continue;
    ShadePoint sp;
    sp.p = Vec3(0), sp.n = n, sp.x_axis = Vec3(1, 0, 0), sp.uv = Vec2(0.5f);
    const Vec3 c = shader.shade(sp, v0);
    // The horizon fade above 75 degrees takes what a cosine lobe has there (about 2 %).
    EXPECT_NEAR(c.x, albedo, 0.04f * albedo) << v0.z;
    EXPECT_LE(c.x, albedo * 1.001f);
  }
}
}  // namespace pelt
