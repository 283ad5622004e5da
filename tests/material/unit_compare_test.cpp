// compare_units: a unit against itself, against a brighter copy, a different profile, a shifted
// matte, and a unit missing a view.
#include <pelt/core/error.h>
#include <pelt/material/unit_compare.h>

#include <gtest/gtest.h>

#include <functional>

namespace pelt {
namespace {

// Three views (160, 90, 10 degrees) of 8 x 16 texels; gray(view, u, v) and alpha(view, u, v) at
// each texel centre (v up from the root end).
using Field = std::function<float(int, float, float)>;
MaterialUnit make_unit(const Field& gray, const Field& alpha, int views = 3) {
  const float thetas[3] = {160, 90, 10};
  MaterialUnit u;
  u.name = "test";
  for (int i = 0; i < views; ++i) {
    UnitView v;
    v.theta = radians(thetas[i]);
    v.image = Image(8, 16, 2);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 8; ++x) {
        const float s = (float(x) + 0.5f) / 8.0f, t = 1.0f - (float(y) + 0.5f) / 16.0f;
        float* p = v.image.pixel(x, y);
        p[0] = gray(i, s, t), p[1] = alpha(i, s, t);
      }
    v.aspect = 0.5f;
    u.views.push_back(std::move(v));
  }
  u.finalize();
  return u;
}

const Field kFlat = [](int, float, float) { return 0.5f; };
// A tuft in the middle half of the image, opaque.
const Field kTuft = [](int, float s, float) { return s > 0.25f && s < 0.75f ? 1.0f : 0.0f; };

TEST(UnitCompare, AUnitAgainstItselfIsIdentical) {
  const Field gray = [](int i, float s, float t) { return 0.2f + 0.1f * float(i) + 0.3f * t * s; };
  const MaterialUnit a = make_unit(gray, kTuft);
  const UnitComparison c = compare_units(a, a);
  ASSERT_EQ(c.views.size(), 3u);
  EXPECT_DOUBLE_EQ(c.matte_iou, 1.0);
  EXPECT_NEAR(c.view_gray_log, 0.0, 1e-9);
  EXPECT_NEAR(c.contrast_log, 0.0, 1e-9);
  EXPECT_NEAR(c.profile_l1, 0.0, 1e-9);
  for (const UnitViewComparison& v : c.views) {
    EXPECT_NEAR(v.coverage_ratio, 1.0, 1e-9);
    EXPECT_GT(v.contrast_a, 0.05);
    EXPECT_DOUBLE_EQ(v.contrast_a, v.contrast_b);
  }
}

// The view gray is relative to each unit's own mean: a copy twice as bright everywhere is the
// same unit; one bright view is not.
TEST(UnitCompare, TheViewGrayIsFreeOfTheUnitsScale) {
  const MaterialUnit a = make_unit(kFlat, kTuft);
  const MaterialUnit twice = make_unit([](int, float, float) { return 1.0f; }, kTuft);
  EXPECT_NEAR(compare_units(a, twice).view_gray_log, 0.0, 1e-9);
  const MaterialUnit one_bright = make_unit([](int i, float, float) { return i == 1 ? 1.0f : 0.5f; }, kTuft);
  const UnitComparison c = compare_units(a, one_bright);
  // B's unit mean is 2/3: its view 1 is 1.5 times it, the others 0.75.
  EXPECT_NEAR(c.views[1].view_gray_ratio, 1.0 / 1.5, 1e-6);
  EXPECT_NEAR(c.views[0].view_gray_ratio, 1.0 / 0.75, 1e-6);
  EXPECT_GT(c.view_gray_log, 0.2);
}

TEST(UnitCompare, AGrayRisingFromRootToTipShowsInTheProfile) {
  const MaterialUnit flat = make_unit(kFlat, kTuft);
  const MaterialUnit rising = make_unit([](int, float, float t) { return 0.1f + 0.8f * t; }, kTuft);
  const UnitComparison c = compare_units(flat, rising);
  const UnitViewComparison& v = c.views[0];
  ASSERT_EQ(v.profile_b.size(), size_t(kUnitProfileBands));
  for (int k = 1; k < kUnitProfileBands; ++k) EXPECT_GT(v.profile_b[size_t(k)], v.profile_b[size_t(k - 1)]);
  for (double p : v.profile_a) EXPECT_NEAR(p, 1.0, 1e-6);
  EXPECT_GT(c.profile_l1, 0.3);
  EXPECT_GT(v.contrast_b, 0.3);
  EXPECT_NEAR(v.contrast_a, 0.0, 1e-6);
  EXPECT_GT(c.contrast_log, 2.0);  // contrast_a is 0: far apart, not left out
}

TEST(UnitCompare, AShiftedMatteLowersTheIou) {
  const MaterialUnit a = make_unit(kFlat, kTuft);
  // Columns 3-6 instead of 2-5: 3 shared of 5 covered.
  const MaterialUnit b =
      make_unit(kFlat, [](int, float s, float) { return s > 0.375f && s < 0.875f ? 1.0f : 0.0f; });
  const UnitComparison c = compare_units(a, b);
  EXPECT_NEAR(c.matte_iou, 3.0 / 5.0, 1e-9);
  EXPECT_NEAR(c.views[0].coverage_ratio, 1.0, 1e-9);
}

TEST(UnitCompare, AMissingViewIsNamed) {
  const MaterialUnit a = make_unit(kFlat, kTuft);
  const MaterialUnit two = make_unit(kFlat, kTuft, 2);
  try {
    compare_units(a, two, "b/unit.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "b/unit.json: no view at theta 10, phi 0 to compare with");
  }
  EXPECT_NO_THROW(compare_units(two, a));  // every view of A has one in B
}

}  // namespace
}  // namespace pelt
