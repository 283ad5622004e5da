// The procedural strand model and its renderer (strands.h).
#include <pelt/core/error.h>
#include <pelt/core/parallel.h>
#include <pelt/strands/strands.h>

#include <gtest/gtest.h>

#include <cmath>

namespace pelt {

namespace {

double mean_channel(const Image& img, int c) {
  double s = 0;
  for (size_t p = 0; p < img.pixel_count(); ++p) s += img.data()[p * img.channels() + size_t(c)];
  return s / double(img.pixel_count());
}

StrandCamera tile_camera(float theta_deg, float phi_deg, int size) {
  StrandCamera cam;
  cam.framing = StrandCamera::Framing::Tile;
  cam.width = cam.height = size;
  const float t = radians(theta_deg), p = radians(phi_deg);
  cam.view = Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
  return cam;
}

}  // namespace

TEST(Strands, TuftsGrowAlongTheTiltAxis) {
  for (StrandPreset preset : {StrandPreset::Fur, StrandPreset::Carpet, StrandPreset::Towel}) {
    const StrandPatch t = make_tuft(preset, 3);
    ASSERT_GT(t.strands.size(), 10u) << strand_preset_name(preset);
    Vec3 tip(0.0f);
    float top = 0.0f;
    for (const Strand& s : t.strands) {
      ASSERT_GE(s.points.size(), 2u);
      ASSERT_EQ(s.points.size(), s.radius.size());
      EXPECT_LT(glm::length(s.points.front()), 0.25f);  // rooted near the origin
      for (const Vec3& p : s.points) top = std::max(top, p.z);
      tip += s.points.back();
    }
    EXPECT_GT(top, 0.6f) << strand_preset_name(preset);
    EXPECT_LT(top, 1.3f) << strand_preset_name(preset);
    if (preset != StrandPreset::Towel) {
      tip = glm::normalize(tip);
      EXPECT_NEAR(tip.x, 0.0f, 1e-4f);
      EXPECT_NEAR(tip.y, 0.0f, 1e-4f);
    }
  }
  // Deterministic per seed.
  EXPECT_EQ(make_tuft(StrandPreset::Fur, 5).strands[7].points,
            make_tuft(StrandPreset::Fur, 5).strands[7].points);
  EXPECT_NE(make_tuft(StrandPreset::Fur, 5).strands[7].points,
            make_tuft(StrandPreset::Fur, 6).strands[7].points);
}

TEST(Strands, PatchesStandOnTheBasePlaneTiltedTowardsX) {
  const StrandPatch p = make_patch(StrandPreset::Fur, 1, 1.0f);
  EXPECT_EQ(p.period, 1.0f);
  EXPECT_NEAR(p.elevation, radians(30.0f), 1e-6f);
  Vec3 mean(0.0f);
  for (const Strand& s : p.strands) {
    const Vec3 r = s.points.front();
    EXPECT_GE(r.x, 0.0f);
    EXPECT_LT(r.x, 1.0f);
    EXPECT_GE(r.y, 0.0f);
    EXPECT_LT(r.y, 1.0f);
    EXPECT_NEAR(r.z, 0.0f, 1e-6f);
    for (const Vec3& q : s.points) EXPECT_GE(q.z, 0.0f);
    mean += glm::normalize(s.points[3] - s.points[0]);
  }
  mean = glm::normalize(mean);
  EXPECT_GT(mean.x, 0.6f);  // leaning towards +x
  EXPECT_NEAR(mean.y, 0.0f, 0.1f);
  const float elev = degrees(std::asin(mean.z));
  EXPECT_GT(elev, 20.0f);
  EXPECT_LT(elev, 55.0f);
  // Twice the tile, four times the tufts.
  EXPECT_NEAR(double(make_patch(StrandPreset::Carpet, 1, 2.0f).strands.size()) /
                  double(make_patch(StrandPreset::Carpet, 1, 1.0f).strands.size()),
              4.0, 0.3);
}

// make_patch builds the patch the Cycles acquisition renders (tools/reference/acquire.py,
// patch_strands; docs/btf.md, "Session 12: the patch as the acquisition has it"): 6 x 6 whole
// tufts a period at the stated density, tilted at the stated elevation, radii scaled with the
// tufts, each strand's albedo the colour times 1 ± v.
TEST(Strands, PatchHasTheAcquisitionsStatistics) {
  struct Expected {
    StrandPreset preset;
    float density, elevation_deg;
    size_t strands_a_tuft;
    Vec3 albedo;
    float variation;
  };
  const Expected expected[] = {{StrandPreset::Fur, 2.6f, 30.0f, 48, Vec3(0.50f, 0.38f, 0.27f), 0.18f},
                               {StrandPreset::Carpet, 4.2f, 90.0f, 52, Vec3(0.46f, 0.15f, 0.11f), 0.10f},
                               {StrandPreset::Towel, 2.9f, 70.0f, 26, Vec3(0.78f, 0.76f, 0.70f), 0.06f}};
  for (const Expected& e : expected) {
    const char* name = strand_preset_name(e.preset);
    const PatchStatistics st = patch_statistics(e.preset);
    EXPECT_EQ(st.density, e.density) << name;
    EXPECT_NEAR(st.elevation, radians(e.elevation_deg), 1e-6f) << name;
    EXPECT_EQ(st.base_albedo, 0.5f * e.albedo) << name;
    const float period = patch_period(e.preset);
    EXPECT_NEAR(period, 6.0f / e.density, 1e-6f) << name;
    const StrandPatch p = make_patch(e.preset, 1, period);
    EXPECT_EQ(p.period, period) << name;
    EXPECT_NEAR(p.elevation, radians(e.elevation_deg), 1e-6f) << name;
    // Tufts per area: the density squared (36 whole tufts of the unit's size a period).
    ASSERT_EQ(p.strands.size(), 36 * e.strands_a_tuft) << name;
    EXPECT_EQ(make_tuft(e.preset, 1).strands.size(), e.strands_a_tuft) << name;
    // The tilt of each tuft: fur and carpet along the root-to-tip lines, the towel's loops along
    // the line from the middle of their ends to their top (the tuft's t axis, turned about z: the
    // towel's loops lean in any azimuth, as the acquisition turns them).
    Vec3 tilt(0.0f), albedo(0.0f);
    float lo = 1e9f, hi = 0.0f, r_lo = 1e9f, r_hi = 0.0f, elevation = 0.0f;
    for (size_t t = 0; t < 36; ++t) {
      Vec3 tuft(0.0f);
      for (size_t i = t * e.strands_a_tuft; i < (t + 1) * e.strands_a_tuft; ++i) {
        const Strand& s = p.strands[i];
        const Vec3 a = s.points.front(), b = s.points.back(), mid = s.points[s.points.size() / 2];
        tuft += e.preset == StrandPreset::Towel ? 2.0f * mid - a - b : b - a;
        albedo += s.albedo;
        const float k = s.albedo.y / e.albedo.y;
        lo = std::min(lo, k), hi = std::max(hi, k);
        EXPECT_NEAR(s.albedo.x / e.albedo.x, k, 1e-5f) << name;  // one factor for all channels
        r_lo = std::min(r_lo, s.radius.back()), r_hi = std::max(r_hi, s.radius.back());
      }
      tuft = glm::normalize(tuft);
      elevation += degrees(std::asin(tuft.z)) / 36.0f;
      tilt += tuft;
    }
    EXPECT_NEAR(elevation, e.elevation_deg, 1.5f) << name;
    if (e.preset == StrandPreset::Fur) {  // turned by at most 12 degrees: all towards +x
      EXPECT_NEAR(degrees(std::atan2(tilt.y, tilt.x)), 0.0f, 3.0f) << name;
    }
    albedo /= float(p.strands.size());
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(albedo[c], e.albedo[c], 0.02f * e.albedo[c]) << name << " " << c;
    EXPECT_GE(lo, 1.0f - e.variation - 1e-5f) << name;
    EXPECT_LE(hi, 1.0f + e.variation + 1e-5f) << name;
    EXPECT_GT(hi - lo, 1.8f * e.variation) << name;  // uniform over the whole range
    // The tip radius (one value in every tuft: fur 0.0015, carpet 0.0056, towel 0.0055) is
    // scaled with its tuft by 0.92-1.08.
    EXPECT_GT(r_hi / r_lo, 1.12f) << name;
    EXPECT_LT(r_hi / r_lo, 1.08f / 0.92f + 1e-4f) << name;
  }
}

TEST(Strands, PatchIsDeterministicPerSeed) {
  for (StrandPreset preset : {StrandPreset::Fur, StrandPreset::Carpet, StrandPreset::Towel}) {
    const float period = patch_period(preset);
    const StrandPatch a = make_patch(preset, 7, period), b = make_patch(preset, 7, period),
                      c = make_patch(preset, 8, period);
    ASSERT_EQ(a.strands.size(), b.strands.size());
    ASSERT_EQ(a.strands.size(), c.strands.size());
    bool differs = false;
    for (size_t i = 0; i < a.strands.size(); ++i) {
      ASSERT_EQ(a.strands[i].points, b.strands[i].points) << strand_preset_name(preset) << " strand " << i;
      ASSERT_EQ(a.strands[i].radius, b.strands[i].radius);
      ASSERT_EQ(a.strands[i].albedo, b.strands[i].albedo);
      differs =
          differs || a.strands[i].points != c.strands[i].points || a.strands[i].albedo != c.strands[i].albedo;
    }
    EXPECT_TRUE(differs) << strand_preset_name(preset);
  }
}

TEST(StrandRender, AnalyticCoverageOfOneFibre) {
  // One straight fibre across an orthographic view: its coverage adds up to its projected area.
  StrandPatch p;
  Strand s;
  const float r = 0.004f;
  for (int k = 0; k <= 10; ++k) s.points.push_back(Vec3(-0.3f + 0.06f * float(k), 0.0f, 0.01f * float(k)));
  s.radius.assign(s.points.size(), r);
  p.strands.push_back(s);
  StrandCamera cam;
  cam.view = Vec3(0, 0, 1);
  cam.up = Vec3(0, 1, 0);
  cam.center = Vec3(0, 0, 0);
  cam.extent = 1.0f;
  cam.width = cam.height = 100;
  for (int ss : {1, 3}) {
    StrandRenderOptions o;
    o.supersampling = ss;
    const Image img = render_strands(p, cam, {}, o).rgba;
    const double covered = mean_channel(img, 3) * img.pixel_count();  // pixels
    const double expected = 2.0 * r * 0.6 * 100.0 * 100.0;            // width x length, in pixels
    EXPECT_NEAR(covered, expected, 0.04 * expected) << "supersampling " << ss;
  }
}

TEST(StrandRender, OneImagePerLightSumsToAllLights) {
  const StrandPatch t = make_tuft(StrandPreset::Fur, 2);
  StrandCamera cam;
  cam.view = Vec3(0, 1, 0);
  cam.up = Vec3(0, 0, 1);
  cam.width = cam.height = 40;
  const std::vector<StrandLight> lights{{Vec3(1, 0, 0), Vec3(0.5f)},
                                        {glm::normalize(Vec3(0, 1, 1)), Vec3(0.2f, 0.3f, 0.4f)},
                                        {Vec3(0, 0, -1), Vec3(1.0f)}};
  const Image all = render_strands(t, cam, lights).rgba;
  const std::vector<StrandImage> each = render_strands_multi(t, cam, lights);
  ASSERT_EQ(each.size(), 3u);
  for (size_t p = 0; p < all.pixel_count(); ++p) {
    for (int c = 0; c < 3; ++c) {
      float sum = 0.0f;
      for (const StrandImage& e : each) sum += e.rgba.data()[p * 4 + size_t(c)];
      ASSERT_NEAR(all.data()[p * 4 + size_t(c)], sum, 1e-4f);
    }
    for (const StrandImage& e : each) ASSERT_EQ(e.rgba.data()[p * 4 + 3], all.data()[p * 4 + 3]);
  }
}

TEST(StrandRender, SelfShadowingDarkensAndLightsBelowTheBaseDoNothing) {
  const StrandPatch patch = make_patch(StrandPreset::Fur, 1, 1.0f);
  const StrandCamera cam = tile_camera(20, 0, 32);
  StrandRenderOptions o;
  o.ground = true;
  const std::vector<StrandLight> light{{glm::normalize(Vec3(0.3f, 0.2f, 1.0f)), Vec3(1.0f)}};
  const Image lit = render_strands(patch, cam, light, o).rgba;
  o.self_shadowing = false;
  const Image flat = render_strands(patch, cam, light, o).rgba;
  EXPECT_LT(mean_channel(lit, 1), 0.9 * mean_channel(flat, 1));
  EXPECT_EQ(mean_channel(lit, 3), 1.0);  // the ground fills every pixel
  o.self_shadowing = true;
  const Image below = render_strands(patch, cam, {{Vec3(0, 0.6f, -0.8f), Vec3(1.0f)}}, o).rgba;
  EXPECT_EQ(mean_channel(below, 0), 0.0);
  o.ambient = 0.1f;
  const Image amb = render_strands(patch, cam, {{Vec3(0, 0.6f, -0.8f), Vec3(1.0f)}}, o).rgba;
  EXPECT_GT(mean_channel(amb, 0), 0.005);
}

// A homogeneous slab: 1,200 straight fibres along y (periodic, one period long) at random x and
// heights, so the fibres above height z have the optical depth tau(z) / cos(theta) along a light
// at theta in the xz plane. The shadow map leaves out the fibres nearest a point towards the
// light (so that a fibre does not shadow itself); what it leaves out, -ln T - tau / cos(theta)
// averaged over the fibres, must be about the same for a grazing light as for one from
// overhead (with slices of fixed height it grew as 1 / cos(theta): 3.9 times at 75 degrees).
TEST(StrandRender, ShadowMapsLeaveOutTheSameSlabAlongEveryLight) {
  StrandPatch patch;
  patch.period = 1.0f;
  const int n = 1200;
  const float r = 0.003f;
  uint64_t state = 12345;
  auto uniform = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return float(state >> 40) / float(1ull << 24);
  };
  std::vector<float> height(n);
  for (int i = 0; i < n; ++i) {
    Strand s;
    const float x = uniform();
    height[size_t(i)] = 0.05f + 0.95f * uniform();
    for (int k = 0; k <= 8; ++k) s.points.push_back(Vec3(x, float(k) / 8.0f, height[size_t(i)]));
    s.radius.assign(s.points.size(), r);
    patch.strands.push_back(std::move(s));
  }
  StrandRenderOptions o;
  const float per_fibre = o.fiber_opacity * 2.0f * r;  // vertical optical depth of one fibre
  double skipped[2] = {0, 0};
  const float thetas[2] = {0.0f, 75.0f};
  for (int t = 0; t < 2; ++t) {
    const float th = radians(thetas[t]);
    const StrandLighting L = light_strands(patch, {{Vec3(std::sin(th), 0.0f, std::cos(th)), Vec3(1.0f)}}, o);
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      int above = 0;
      for (int j = 0; j < n; ++j) above += height[size_t(j)] > height[size_t(i)];
      const double tau = double(above) * per_fibre / std::cos(th);
      for (int k = 0; k <= 8; ++k)
        sum += -std::log(double(L.point_transmittance[size_t(i) * 9 + size_t(k)])) - tau;
    }
    skipped[t] = -sum / (9.0 * n);
  }
  EXPECT_GT(skipped[0], 0.0);
  EXPECT_LT(skipped[0], 0.6);
  EXPECT_LT(skipped[1], 1.5 * skipped[0]) << skipped[0] << " overhead, " << skipped[1] << " at 75 degrees";
  EXPECT_GT(skipped[1], 0.5 * skipped[0]) << skipped[0] << " overhead, " << skipped[1] << " at 75 degrees";
}

TEST(StrandRender, TileFramingIsPeriodic) {
  // The patch shifted by half a period renders as the image rolled by half its width.
  const StrandPatch patch = make_patch(StrandPreset::Towel, 4, 1.0f);
  StrandPatch shifted = patch;
  for (Strand& s : shifted.strands)
    for (Vec3& p : s.points) p.x += 0.5f;
  const StrandCamera cam = tile_camera(40, 30, 32);
  const std::vector<StrandLight> light{{glm::normalize(Vec3(-0.3f, 0.4f, 1.0f)), Vec3(1.0f)}};
  StrandRenderOptions o;
  o.ground = true;
  o.shadow_resolution = 32;  // so the half-period shift is a whole number of shadow cells
  const Image a = render_strands(patch, cam, light, o).rgba, b = render_strands(shifted, cam, light, o).rgba;
  double diff = 0.0, mean = 0.0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      for (int c = 0; c < 4; ++c) {
        diff += std::abs(a.at(x, y, c) - b.at((x + 16) % 32, y, c));
        mean += a.at(x, y, c);
      }
  EXPECT_LT(diff, 0.01 * mean);
}

TEST(StrandRender, SameImageOnAnyThreadCount) {
  const StrandPatch patch = make_patch(StrandPreset::Carpet, 2, 1.0f);
  const StrandCamera cam = tile_camera(50, 200, 24);
  std::vector<StrandLight> lights;
  for (int i = 0; i < 5; ++i)
    lights.push_back({glm::normalize(Vec3(std::cos(float(i)), std::sin(float(i)), 1.0f)), Vec3(1.0f)});
  set_thread_count(1);
  const std::vector<StrandImage> one = render_strands_multi(patch, cam, lights);
  set_thread_count(2);
  const std::vector<StrandImage> two = render_strands_multi(patch, cam, lights);
  set_thread_count(0);
  for (size_t i = 0; i < lights.size(); ++i) EXPECT_EQ(one[i].rgba.data(), two[i].rgba.data());
}

}  // namespace pelt

namespace pelt {
namespace {

// ∫ radiance(E) · sinθ_E dω over all eye directions E (θ_E from T = z), over π sinθ_L: the
// share of the light a fibre intercepts that it sends back out (units of strands.h: a light of
// colour 1 has irradiance π).
template <class Radiance>
double scattered_share(float theta_l_deg, Radiance radiance) {
  const float tl = radians(theta_l_deg);
  const Vec3 T(0, 0, 1), L(std::sin(tl), 0.0f, std::cos(tl));
  constexpr int NT = 360, NP = 360;
  double sum = 0.0;
  for (int i = 0; i < NT; ++i) {
    const float te = (float(i) + 0.5f) * kPi / NT, st = std::sin(te);
    for (int j = 0; j < NP; ++j) {
      const float pe = (float(j) + 0.5f) * 2.0f * kPi / NP;
      const Vec3 E(st * std::cos(pe), st * std::sin(pe), std::cos(te));
      sum += double(radiance(T, L, E)) * st * st;
    }
  }
  return sum * (kPi / NT) * (2.0 * kPi / NP) / (kPi * std::sin(tl));
}

}  // namespace

TEST(FibreModel, WhiteFurnaceAFibreOfAlbedoOneScattersWhatItReceives) {
  for (float shininess : {12.0f, 60.0f}) {
    const FibreScattering fs(shininess);
    for (float tl : {90.0f, 60.0f, 30.0f, 10.0f}) {
      const double diffuse = scattered_share(tl, FibreScattering::lambert_cylinder);
      EXPECT_NEAR(diffuse, 1.0, 0.01) << "θ_L " << tl;  // a Lambertian cylinder of albedo 1: all of it
      const double spec = scattered_share(
          tl, [&](const Vec3& T, const Vec3& L, const Vec3& E) { return fs.specular(T, L, E); });
      EXPECT_NEAR(spec, FibreScattering::kFresnel, 0.1 * FibreScattering::kFresnel) << "θ_L " << tl;
      const double all = scattered_share(
          tl, [&](const Vec3& T, const Vec3& L, const Vec3& E) { return fs.single(T, L, E, 1.0f); });
      EXPECT_LE(all, 1.01) << "shininess " << shininess << ", θ_L " << tl;
      EXPECT_GT(all, 0.97) << "shininess " << shininess << ", θ_L " << tl;
      // Albedo 0.5 scatters (1 − F_R) / 2 diffusely.
      const double half = scattered_share(tl, [&](const Vec3& T, const Vec3& L, const Vec3& E) {
        return fs.single(T, L, E, 0.5f) - fs.specular(T, L, E);
      });
      EXPECT_NEAR(half, 0.5 * (1.0 - FibreScattering::kFresnel), 0.01);
    }
  }
  // The furnace catches a model that creates light: Kajiya–Kay's diffuse term a sin(T, L)
  // sends out π times what the fibre receives.
  const double kk = scattered_share(90.0f, [](const Vec3& T, const Vec3& L, const Vec3&) {
    return std::sqrt(std::max(0.0f, 1.0f - glm::dot(T, L) * glm::dot(T, L)));
  });
  EXPECT_NEAR(kk, double(kPi), 0.02);
}

TEST(FibreModel, LambertCylinderFallsOffAsTheLightMovesBehindTheFibre) {
  const Vec3 T(0, 0, 1), E(1, 0, 0);
  // ψ = 0: π/4; ψ = 90°: 1/4; ψ = 180°: 0 (sin θ_L = 1).
  EXPECT_NEAR(FibreScattering::lambert_cylinder(T, Vec3(1, 0, 0), E), kPi / 4, 1e-5);
  EXPECT_NEAR(FibreScattering::lambert_cylinder(T, Vec3(0, 1, 0), E), 0.25, 1e-5);
  EXPECT_NEAR(FibreScattering::lambert_cylinder(T, Vec3(-1, 0, 0), E), 0.0, 1e-5);
  EXPECT_NEAR(FibreScattering::lambert_cylinder(T, glm::normalize(Vec3(1, 0, 1)), E),
              kPi / 4 * std::sqrt(0.5f), 1e-5);
  EXPECT_EQ(FibreScattering::lambert_cylinder(T, T, E), 0.0f);  // light along the fibre
}

TEST(FibreModel, MultipleScatteringVanishesWithAlbedoAndGrowsWithDensity) {
  EXPECT_EQ(FibreScattering::multiple(0.0f, 1.0f, 1.0f, 1.0f), 0.0f);
  float last = 0.0f;
  for (float a : {0.01f, 0.1f, 0.3f, 0.6f, 0.9f, 1.0f}) {
    const float m = FibreScattering::multiple(a, 0.8f, 0.7f, 1.0f);
    EXPECT_GT(m, last) << a;
    last = m;
  }
  // Of order a² as a → 0 (a single scattering event is not part of it).
  EXPECT_LT(FibreScattering::multiple(0.01f, 0.8f, 0.7f, 1.0f),
            0.01f * FibreScattering::multiple(0.1f, 0.8f, 0.7f, 1.0f) * 2.0f);
  // Hapke's closed form: a = 1, μ0 = μ = 1: (1/4)(1/2)(3² − 1) = 1.
  EXPECT_NEAR(FibreScattering::multiple(1.0f, 1.0f, 1.0f, 1.0f), 1.0f, 1e-5f);
  EXPECT_EQ(FibreScattering::multiple(0.5f, 0.0f, 1.0f, 1.0f), 0.0f);  // no light from the horizon
  EXPECT_EQ(FibreScattering::multiple(0.5f, 1.0f, 1.0f, 0.0f), 0.0f);  // no fibres

  // In a rendered patch (no shadows, a black base: radiance = a · diffuse + specular + M(a), M of
  // order a²), the second difference in the albedo leaves M's curvature; the same strands over a
  // smaller period (a denser patch) have more of it.
  auto multiple_share = [](float period) {
    StrandPatch patch = make_patch(StrandPreset::Towel, 3, 1.0f);
    patch.period = period;
    StrandRenderOptions o;
    o.fibre = FibreModel::Lambert;  // the model with the multiple-scattering term
    o.self_shadowing = false;
    o.ground = true;
    o.ground_albedo = Vec3(0.0f);
    const StrandCamera cam = tile_camera(20, 0, 24);
    const std::vector<StrandLight> light{{glm::normalize(Vec3(0.2f, 0.1f, 1.0f)), Vec3(1.0f)}};
    auto radiance = [&](float a) {
      for (Strand& s : patch.strands) s.albedo = Vec3(a);
      return mean_channel(render_strands(patch, cam, light, o).rgba, 0);
    };
    return radiance(0.9f) - 2.0 * radiance(0.45f) + radiance(0.0f);
  };
  const double sparse = multiple_share(2.0f), dense = multiple_share(1.0f);
  EXPECT_GT(sparse, 0.01);
  EXPECT_GT(dense, 1.1 * sparse) << dense << " vs " << sparse;
}

// The mean cosine of the scattering angle (cos Θ = −L·E) of a fibre along z lit from L, by
// quadrature over all eye directions, weighted by the power `radiance(E)` sends each way (radiance
// × projected width).
template <class Radiance>
double asymmetry_by_quadrature(const Vec3& L, Radiance radiance) {
  constexpr int NT = 240, NP = 240;
  double power = 0.0, moment = 0.0;
  for (int i = 0; i < NT; ++i) {
    const float te = (float(i) + 0.5f) * kPi / NT, st = std::sin(te);
    for (int j = 0; j < NP; ++j) {
      const float pe = (float(j) + 0.5f) * 2.0f * kPi / NP;
      const Vec3 E(st * std::cos(pe), st * std::sin(pe), std::cos(te));
      const double w = double(radiance(E)) * st * st;
      power += w, moment += w * double(-glm::dot(L, E));
    }
  }
  return power > 0.0 ? moment / power : 0.0;
}

// A Lambertian cylinder's asymmetry against the closed form.
TEST(FibreModel, LambertCylinderScattersBackwardsWithAsymmetryMinusPiOverSixSinThetaL) {
  const Vec3 T(0, 0, 1);
  for (float tl_deg : {90.0f, 60.0f, 30.0f, 10.0f, 0.0f}) {
    const float tl = radians(tl_deg);
    const Vec3 L(std::sin(tl), 0.0f, std::cos(tl));
    const double g =
        asymmetry_by_quadrature(L, [&](const Vec3& E) { return FibreScattering::lambert_cylinder(T, L, E); });
    EXPECT_NEAR(FibreScattering::cylinder_asymmetry(std::sin(tl)), g, 2e-3) << "θ_L " << tl_deg;
  }
  EXPECT_NEAR(FibreScattering::cylinder_asymmetry(1.0f), -kPi / 6.0f, 1e-6f);
  EXPECT_EQ(FibreScattering::cylinder_asymmetry(0.0f), 0.0f);
}

// The R lobe's asymmetry by quadrature of the lobe itself; and the fibre's albedo and asymmetry
// mix the two parts by their shares.
TEST(FibreModel, SpecularLobeTurnsForwardsAsTheLightComesAlongTheFibre) {
  const Vec3 T(0, 0, 1);
  for (float shininess : {12.0f, 60.0f}) {
    const FibreScattering fs(shininess);
    float last = -1.0f;
    for (float tl_deg : {90.0f, 60.0f, 30.0f, 10.0f}) {
      const float tl = radians(tl_deg);
      const Vec3 L(std::sin(tl), 0.0f, std::cos(tl));
      const double quadrature =
          asymmetry_by_quadrature(L, [&](const Vec3& E) { return fs.specular(T, L, E); });
      const float g = fs.specular_asymmetry(std::cos(tl));
      EXPECT_NEAR(g, quadrature, 0.01) << shininess << ", θ_L " << tl_deg;
      EXPECT_GT(g, last) << shininess << ", θ_L " << tl_deg;
      last = g;
    }
    EXPECT_GT(last, 0.5f);  // nearly along the fibre: mostly forwards
  }
  EXPECT_EQ(FibreScattering::fibre_albedo(1.0f), 1.0f);  // the white furnace
  EXPECT_EQ(FibreScattering::fibre_albedo(0.0f), FibreScattering::kFresnel);
  EXPECT_NEAR(FibreScattering::fibre_asymmetry(0.4f, -0.3f, -0.3f), -0.3f, 1e-6f);
  EXPECT_NEAR(FibreScattering::fibre_asymmetry(0.0f, -0.5f, 0.7f), 0.7f, 1e-6f);  // only the R lobe
  const float a = 0.5f, gd = -0.4f, gr = 0.6f;
  EXPECT_NEAR(FibreScattering::fibre_asymmetry(a, gd, gr),
              ((1.0f - FibreScattering::kFresnel) * a * gd + FibreScattering::kFresnel * gr) /
                  FibreScattering::fibre_albedo(a),
              1e-6f);
}

TEST(FibreModel, SimilarAlbedoIsTheAlbedoAtZeroAsymmetryAndStaysWithinBounds) {
  for (float a : {0.0f, 0.1f, 0.27f, 0.5f, 0.78f, 0.95f, 1.0f}) {
    EXPECT_EQ(FibreScattering::similar_albedo(a, 0.0f), a);
    float last = 2.0f;
    for (float g : {-1.0f, -0.52f, -0.2f, 0.0f, 0.3f, 0.86f, 1.0f}) {
      const float s = FibreScattering::similar_albedo(a, g);
      EXPECT_GE(s, 0.0f) << a << ", " << g;
      EXPECT_LE(s, 1.0f) << a << ", " << g;
      EXPECT_LE(s, last) << a << ", " << g;  // falls as the scattering turns forwards
      last = s;
      if (a > 0.0f && a < 1.0f && g > 0.0f) {
        EXPECT_LT(s, a) << a << ", " << g;
      }
      if (a > 0.0f && a < 1.0f && g < 0.0f) {
        EXPECT_GT(s, a) << a << ", " << g;
      }
    }
  }
  EXPECT_EQ(FibreScattering::similar_albedo(1.0f, 0.86f), 1.0f);           // no absorption stays none
  EXPECT_EQ(FibreScattering::similar_albedo(0.5f, 1.0f), 0.0f);            // all forwards: nothing diffuses
  EXPECT_NEAR(FibreScattering::similar_albedo(0.5f, -0.5f), 0.6f, 1e-6f);  // 0.5 · 1.5 / 1.25
}

TEST(FibreModel, AnisotropicMultipleScatteringReducesToTheIsotropicTermAndConservesEnergy) {
  for (float a : {0.1f, 0.5f, 0.9f})
    for (float tau : {0.0f, 0.4f, 3.0f})
      for (float mu0 : {0.26f, 0.7f, 1.0f}) {
        const float iso = FibreScattering::multiple(a, mu0, 0.8f, 1.0f - std::exp(-tau));
        EXPECT_EQ(FibreScattering::multiple(a, 0.0f, mu0, 0.8f, tau), iso) << a << ", " << tau;
        if (tau > 0.0f) {
          EXPECT_LT(FibreScattering::multiple(a, 0.5f, mu0, 0.8f, tau), iso) << a << ", " << tau;
          EXPECT_GT(FibreScattering::multiple(a, -0.5f, mu0, 0.8f, tau), iso) << a << ", " << tau;
        }
      }
  // Energy: the plane albedo 2 ∫ R μ dμ / μ0 of the whole reflection (single + multiple) of a
  // thick layer stays within 1 for every albedo below 1 and asymmetry; at albedo 1 it is 1 to
  // within Hapke's closed form of H (4 % over at μ0 = 1).
  for (float a : {0.3f, 0.7f, 0.95f, 1.0f})
    for (float g : {-0.52f, 0.0f, 0.86f})
      for (float mu0 : {0.26f, 0.5f, 1.0f}) {
        const float as = FibreScattering::similar_albedo(a, g);
        double albedo = 0.0;
        constexpr int N = 400;
        for (int i = 0; i < N; ++i) {
          const float mu = (float(i) + 0.5f) / N;
          const float r = 0.25f * as * mu0 / (mu0 + mu) + FibreScattering::multiple(a, g, mu0, mu, 50.0f);
          albedo += 2.0 * double(r) * mu / N / mu0;
        }
        EXPECT_LE(albedo, a < 1.0f ? 1.0 : 1.045) << a << ", " << g << ", " << mu0;
        if (a == 1.0f) {
          EXPECT_GT(albedo, 0.96) << g << ", " << mu0;
        }
        EXPECT_GT(albedo, 0.0) << a << ", " << g << ", " << mu0;
      }
}

// The layer a patch's fibres make: straight vertical fibres (T = z) lit at θ meet the light at
// θ_L = θ, so g = −(π/6) sin θ, and their optical depth is opacity · n · 2 r h sin θ / (P² cos θ).
TEST(FibreModel, LayerScatteringOfVerticalFibres) {
  StrandPatch patch;
  patch.period = 1.0f;
  for (int i = 0; i < 4; ++i) {
    Strand s;
    s.points = {Vec3(0.25f * float(i), 0.3f, 0.0f), Vec3(0.25f * float(i), 0.3f, 0.5f),
                Vec3(0.25f * float(i), 0.3f, 1.0f)};
    s.radius = {0.01f, 0.01f, 0.01f};
    patch.strands.push_back(s);
  }
  const FibreScattering fs(60.0f);
  for (float theta_deg : {0.0f, 30.0f, 60.0f}) {
    const float t = radians(theta_deg);
    const LayerScattering layer = layer_scattering(patch, Vec3(std::sin(t), 0.0f, std::cos(t)), 0.7f, fs);
    EXPECT_NEAR(layer.diffuse_asymmetry, -kPi / 6.0f * std::sin(t), 1e-5f) << theta_deg;
    // (Along the fibres nothing is intercepted: no depth, no asymmetry.)
    EXPECT_NEAR(layer.specular_asymmetry, theta_deg > 0.0f ? fs.specular_asymmetry(std::cos(t)) : 0.0f, 1e-5f)
        << theta_deg;
    EXPECT_NEAR(layer.depth, 0.7f * 4.0f * 2.0f * 0.01f * std::sin(t) / std::cos(t), 1e-5f) << theta_deg;
  }
  EXPECT_EQ(layer_scattering(patch, Vec3(1, 0, 0), 0.7f, fs).depth, 0.0f);  // the horizon
  patch.period = 0.0f;
  EXPECT_EQ(layer_scattering(patch, Vec3(0, 0, 1), 0.7f, fs).depth, 0.0f);  // a lone tuft
  // The presets' fibres back-scatter, less than a cylinder across the light.
  for (StrandPreset preset : {StrandPreset::Fur, StrandPreset::Carpet, StrandPreset::Towel}) {
    const LayerScattering layer = layer_scattering(make_patch(preset, 1, 1.0f), Vec3(0, 0, 1), 0.7f, fs);
    EXPECT_LT(layer.diffuse_asymmetry, -0.05f) << strand_preset_name(preset);
    EXPECT_GT(layer.diffuse_asymmetry, -kPi / 6.0f) << strand_preset_name(preset);
    EXPECT_LT(FibreScattering::fibre_asymmetry(0.5f, layer.diffuse_asymmetry, layer.specular_asymmetry),
              -0.05f)
        << strand_preset_name(preset);
    EXPECT_GT(layer.depth, 0.1f) << strand_preset_name(preset);
  }
}

// A rendered patch carries the anisotropic term with its layer's asymmetry: with no shadows and a
// black base, the second difference of the radiance in the albedo is the fibres' coverage times
// that of M(a, g) (single scattering is linear in a, the R lobe does not depend on it).
TEST(FibreModel, RenderedPatchCarriesTheMultipleScatteringOfItsLayer) {
  StrandPatch patch = make_patch(StrandPreset::Towel, 3, 1.0f);
  StrandRenderOptions o;
  o.fibre = FibreModel::Lambert;
  o.self_shadowing = false;
  o.ground_albedo = Vec3(0.0f);
  const StrandCamera cam = tile_camera(20, 0, 24);
  const Vec3 l = glm::normalize(Vec3(0.5f, 0.1f, 1.0f));
  const std::vector<StrandLight> light{{l, Vec3(1.0f)}};
  const double coverage = mean_channel(render_strands(patch, cam, light, o).rgba, 3);  // no base
  o.ground = true;
  auto radiance = [&](float a) {
    for (Strand& s : patch.strands) s.albedo = Vec3(a);
    return mean_channel(render_strands(patch, cam, light, o).rgba, 0);
  };
  const double rendered = radiance(0.9f) - 2.0 * radiance(0.45f) + radiance(0.0f);
  const FibreScattering fs(patch.shading.shininess);
  const LayerScattering layer = layer_scattering(patch, l, o.fiber_opacity, fs);
  auto expected = [&](bool anisotropic) {
    auto m = [&](float a) {
      const float g = FibreScattering::fibre_asymmetry(a, layer.diffuse_asymmetry, layer.specular_asymmetry);
      return double(FibreScattering::multiple(FibreScattering::fibre_albedo(a), anisotropic ? g : 0.0f, l.z,
                                              cam.view.z, layer.depth));
    };
    return coverage * (m(0.9f) - 2.0 * m(0.45f) + m(0.0f));
  };
  EXPECT_LT(layer.diffuse_asymmetry, -0.1f);
  EXPECT_NEAR(rendered, expected(true), 0.01 * expected(true));
  EXPECT_GT(rendered, 1.05 * expected(false));  // more than isotropic fibres would give
}

TEST(FibreModel, BothModelsRenderAndDiffer) {
  EXPECT_EQ(parse_fibre_model("lambert"), FibreModel::Lambert);
  EXPECT_EQ(parse_fibre_model("kajiya-kay"), FibreModel::KajiyaKay);
  EXPECT_STREQ(fibre_model_name(FibreModel::KajiyaKay), "kajiya-kay");
  EXPECT_THROW(parse_fibre_model("marschner"), UsageError);
  const StrandPatch patch = make_patch(StrandPreset::Fur, 1, 1.0f);
  const StrandCamera cam = tile_camera(30, 0, 24);
  StrandRenderOptions o;
  o.fibre = FibreModel::Lambert;
  o.ground = true;
  const std::vector<StrandLight> light{{glm::normalize(Vec3(-0.5f, 0.1f, 1.0f)), Vec3(1.0f)}};
  const double lambert = mean_channel(render_strands(patch, cam, light, o).rgba, 1);
  o.fibre = FibreModel::KajiyaKay;
  const double kk = mean_channel(render_strands(patch, cam, light, o).rgba, 1);
  EXPECT_GT(lambert, 0.01);
  EXPECT_GT(std::abs(lambert - kk), 0.1 * kk) << lambert << " vs " << kk;
}

}  // namespace pelt
