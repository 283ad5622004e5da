// View selection (paper §4.3): nearest and blend, at the poles and across the φ seam.
#include <pelt/material/view_select.h>

#include <gtest/gtest.h>

#include <cmath>

namespace pelt {

namespace {

UnitView view(float theta_deg, float phi_deg = 0.0f) {
  UnitView v;
  v.theta = radians(theta_deg);
  v.phi = radians(phi_deg);
  v.image = Image(2, 2, 2, 0.5f);
  return v;
}

// The paper's five angles (§5), listed as the paper lists them.
MaterialUnit paper_unit() {
  MaterialUnit u;
  u.kind = UnitKind::Isotropic;
  for (float t : {160.0f, 130.0f, 90.0f, 40.0f, 10.0f}) u.views.push_back(view(t));
  u.finalize();
  return u;
}

// θ in {10, 40, 90, 130, 160} x φ in {0, 90, 180, 270}: 20 views, θ major.
MaterialUnit ring_unit() {
  MaterialUnit u;
  u.kind = UnitKind::Anisotropic;
  for (float t : {10.0f, 40.0f, 90.0f, 130.0f, 160.0f})
    for (float p : {0.0f, 90.0f, 180.0f, 270.0f}) u.views.push_back(view(t, p));
  u.finalize();
  return u;
}

int ring_index(float theta_deg, float phi_deg) {
  const float ts[] = {10, 40, 90, 130, 160}, ps[] = {0, 90, 180, 270};
  int ti = -1, pi = -1;
  for (int i = 0; i < 5; ++i) ti = ts[i] == theta_deg ? i : ti;
  for (int i = 0; i < 4; ++i) pi = ps[i] == phi_deg ? i : pi;
  return ti * 4 + pi;
}

int nearest(const MaterialUnit& u, float theta_deg, float phi_deg = 0.0f) {
  const ViewChoice c = select_view(u, radians(theta_deg), radians(phi_deg));
  EXPECT_EQ(c.count, 1);
  EXPECT_EQ(c.views[0].weight, 1.0f);
  return c.views[0].index;
}

float weight_of(const ViewChoice& c, int index) {
  for (int k = 0; k < c.count; ++k)
    if (c.views[size_t(k)].index == index) return c.views[size_t(k)].weight;
  return 0.0f;
}

void expect_normalised(const ViewChoice& c) {
  ASSERT_GE(c.count, 1);
  ASSERT_LE(c.count, 3);
  float sum = 0.0f;
  for (int k = 0; k < c.count; ++k) {
    EXPECT_GT(c.views[size_t(k)].weight, 0.0f);
    if (k > 0) {
      EXPECT_GE(c.views[size_t(k - 1)].weight, c.views[size_t(k)].weight);
    }
    sum += c.views[size_t(k)].weight;
  }
  EXPECT_NEAR(sum, 1.0f, 1e-6f);
}

}  // namespace

TEST(ViewSelect, IsotropicNearestTheta) {
  const MaterialUnit u = paper_unit();  // indices: 160->0, 130->1, 90->2, 40->3, 10->4
  EXPECT_EQ(nearest(u, 0.0f), 4);       // looking down the strands from the tips' side
  EXPECT_EQ(nearest(u, 180.0f), 0);     // from behind the roots
  EXPECT_EQ(nearest(u, 24.9f), 4);
  EXPECT_EQ(nearest(u, 25.1f), 3);
  EXPECT_EQ(nearest(u, 64.9f), 3);
  EXPECT_EQ(nearest(u, 65.1f), 2);
  EXPECT_EQ(nearest(u, 109.0f), 2);
  EXPECT_EQ(nearest(u, 111.0f), 1);
  EXPECT_EQ(nearest(u, 144.0f), 1);
  EXPECT_EQ(nearest(u, 144.0f, 200.0f), 1);  // φ means nothing to an isotropic unit
  EXPECT_EQ(nearest(u, 146.0f), 0);
}

TEST(ViewSelect, IsotropicBlendIsLinearInTheta) {
  const MaterialUnit u = paper_unit();
  ViewChoice c = blend_views(u, radians(100.0f), 0.0f);
  ASSERT_EQ(c.count, 2);
  EXPECT_NEAR(weight_of(c, 2), 0.75f, 1e-5f);  // 90°
  EXPECT_NEAR(weight_of(c, 1), 0.25f, 1e-5f);  // 130°
  EXPECT_EQ(c.views[0].index, 2);
  // Clamped at the ends, at and beyond the poles.
  for (float t : {0.0f, 5.0f, 10.0f}) {
    c = blend_views(u, radians(t), 0.0f);
    ASSERT_EQ(c.count, 1);
    EXPECT_EQ(c.views[0].index, 4);
    EXPECT_EQ(c.views[0].weight, 1.0f);
  }
  for (float t : {160.0f, 170.0f, 180.0f}) {
    c = blend_views(u, radians(t), 0.0f);
    ASSERT_EQ(c.count, 1);
    EXPECT_EQ(c.views[0].index, 0);
  }
  // Exactly one view of weight exactly 1 on every sampled angle.
  for (size_t i = 0; i < u.views.size(); ++i) {
    c = blend_views(u, u.views[i].theta, 1.0f);
    ASSERT_EQ(c.count, 1);
    EXPECT_EQ(c.views[0].index, int(i));
    EXPECT_EQ(c.views[0].weight, 1.0f);
  }
  for (float t = 0.0f; t <= 180.0f; t += 0.7f) expect_normalised(blend_views(u, radians(t), 0.0f));
}

TEST(ViewSelect, AnisotropicNearestDirection) {
  const MaterialUnit u = ring_unit();
  EXPECT_EQ(nearest(u, 90.0f, 90.0f), ring_index(90, 90));
  EXPECT_EQ(nearest(u, 85.0f, 100.0f), ring_index(90, 90));
  EXPECT_EQ(nearest(u, 120.0f, 170.0f), ring_index(130, 180));
  // Across the φ seam: 359° and 1° are both next to φ = 0.
  EXPECT_EQ(nearest(u, 90.0f, 359.0f), ring_index(90, 0));
  EXPECT_EQ(nearest(u, 90.0f, 1.0f), ring_index(90, 0));
  EXPECT_EQ(nearest(u, 90.0f, 314.0f), ring_index(90, 270));
  EXPECT_EQ(nearest(u, 90.0f, 316.0f), ring_index(90, 0));
  // Poles: every view of the nearest ring is equally near; the one listed first wins, whatever φ.
  EXPECT_EQ(nearest(u, 0.0f, 0.0f), ring_index(10, 0));
  EXPECT_EQ(nearest(u, 0.0f, 123.0f), ring_index(10, 0));
  EXPECT_EQ(nearest(u, 180.0f, 250.0f), ring_index(160, 0));
  // Near the pole the azimuth decides.
  EXPECT_EQ(nearest(u, 3.0f, 180.0f), ring_index(10, 180));
  EXPECT_EQ(nearest(u, 177.0f, 265.0f), ring_index(160, 270));
}

TEST(ViewSelect, AnisotropicBlendIsExactOnSamplesAndSumsToOne) {
  const MaterialUnit u = ring_unit();
  for (size_t i = 0; i < u.views.size(); ++i) {
    const ViewChoice c = blend_views(u, u.views[i].theta, u.views[i].phi);
    ASSERT_EQ(c.count, 1) << i;
    EXPECT_EQ(c.views[0].index, int(i));
    EXPECT_EQ(c.views[0].weight, 1.0f);
  }
  for (float t = 0.0f; t <= 180.0f; t += 3.1f)
    for (float p = 0.0f; p < 360.0f; p += 7.3f) expect_normalised(blend_views(u, radians(t), radians(p)));
  // Poles: the three first-listed views of the nearest ring share equally.
  ViewChoice c = blend_views(u, 0.0f, 0.0f);
  ASSERT_EQ(c.count, 3);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c.views[size_t(k)].weight, 1.0f / 3.0f, 1e-6f);
  c = blend_views(u, kPi, 0.0f);
  expect_normalised(c);
  EXPECT_EQ(c.views[0].index, ring_index(160, 0));
  // Across the seam the weights mirror: φ = 350 and φ = 10 weigh (90, 0) the same.
  const ViewChoice a = blend_views(u, radians(90.0f), radians(350.0f)),
                   b = blend_views(u, radians(90.0f), radians(10.0f));
  EXPECT_NEAR(weight_of(a, ring_index(90, 0)), weight_of(b, ring_index(90, 0)), 1e-5f);
  EXPECT_NEAR(weight_of(a, ring_index(90, 270)), weight_of(b, ring_index(90, 90)), 1e-5f);
  EXPECT_GT(weight_of(a, ring_index(90, 0)), 0.5f);
  // The weights vary continuously along a path through the seam and near samples.
  float worst = 0.0f;
  ViewChoice prev = blend_views(u, radians(60.0f), radians(300.0f));
  for (int k = 1; k <= 4000; ++k) {
    const float s = float(k) / 4000.0f;
    const ViewChoice cur = blend_views(u, radians(60.0f + 35.0f * s), radians(300.0f + 100.0f * s));
    for (int i = 0; i < int(u.views.size()); ++i)
      worst = std::max(worst, std::abs(weight_of(cur, i) - weight_of(prev, i)));
    prev = cur;
  }
  EXPECT_LT(worst, 0.02f);
}

TEST(ViewSelect, ChooseFollowsTheSceneMode) {
  const MaterialUnit u = paper_unit();
  EXPECT_EQ(choose_views(u, UnitSelect::Nearest, radians(100.0f), 0.0f).count, 1);
  EXPECT_EQ(choose_views(u, UnitSelect::Blend, radians(100.0f), 0.0f).count, 2);
}

TEST(ViewSelect, TiltFrameAngles) {
  const Vec3 t(0, 0, 1), n = glm::normalize(Vec3(1, 0, 1));
  const TiltFrame f = make_tilt_frame(t, n);
  EXPECT_NEAR(glm::length(f.r - Vec3(1, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(f.s - Vec3(0, 1, 0)), 0.0f, 1e-6f);
  ViewAngles a = view_angles(f, Vec3(0, 1, 0));
  EXPECT_NEAR(degrees(a.theta), 90.0f, 1e-4f);
  EXPECT_NEAR(degrees(a.phi), 90.0f, 1e-4f);
  a = view_angles(f, glm::normalize(Vec3(0, -1, -1)));
  EXPECT_NEAR(degrees(a.theta), 135.0f, 1e-4f);
  EXPECT_NEAR(degrees(a.phi), 270.0f, 1e-4f);
  a = view_angles(f, t);
  EXPECT_EQ(a.theta, 0.0f);
  EXPECT_EQ(a.phi, 0.0f);
  a = view_angles(f, -t);
  EXPECT_NEAR(a.theta, kPi, 1e-6f);
  // Normal along the tilt: the fallback's perpendicular part is the reference axis.
  const TiltFrame g = make_tilt_frame(t, t, Vec3(0, 1, 0.3f));
  EXPECT_NEAR(glm::length(g.r - Vec3(0, 1, 0)), 0.0f, 1e-6f);
  const TiltFrame h = make_tilt_frame(t, t, t);
  EXPECT_NEAR(glm::dot(h.r, t), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(h.r), 1.0f, 1e-6f);
  // Round trip with unit_direction.
  for (float th : {0.3f, 1.2f, 2.9f})
    for (float ph : {0.1f, 3.0f, 6.1f}) {
      const Vec3 d = unit_direction(th, ph);
      const ViewAngles b = view_angles(f, d.x * f.r + d.y * f.s + d.z * f.t);
      EXPECT_NEAR(b.theta, th, 1e-5f);
      EXPECT_NEAR(b.phi, ph, 1e-5f);
    }
}

TEST(ViewSelect, ImageAxesAreRightHandedWithTiltUp) {
  for (float th : {0.0f, 0.2f, 1.5f, 3.0f, kPi})
    for (float ph : {0.0f, 1.0f, 4.0f}) {
      const ImageAxes a = unit_image_axes(th, ph);
      EXPECT_NEAR(glm::length(glm::cross(a.right, a.up) - a.toward_eye), 0.0f, 1e-5f);
      EXPECT_NEAR(glm::dot(a.up, a.toward_eye), 0.0f, 1e-6f);
      EXPECT_GE(a.up.z, -1e-6f);  // the tilt axis never points down the image
      if (std::sin(th) > 1e-3f) {
        const Vec3 ph_edge = glm::normalize(glm::cross(Vec3(0, 0, 1), a.toward_eye));  // the paper's ph
        EXPECT_NEAR(glm::length(ph_edge - a.right), 0.0f, 1e-5f);
      }
    }
}

}  // namespace pelt
