#include <pelt/core/error.h>
#include <pelt/core/math.h>
#include <pelt/core/text.h>
#include <pelt/material/unit_compare.h>

#include <algorithm>
#include <cmath>

namespace pelt {
namespace {

// Alpha-weighted sums of one view's gray on A's grid: in total and per band of v.
struct ViewSums {
  double a = 0, ga = 0, gga = 0;
  double band_a[kUnitProfileBands] = {}, band_ga[kUnitProfileBands] = {};
  void add(float gray, float alpha, float v) {
    a += alpha, ga += gray * alpha, gga += double(gray) * gray * alpha;
    const int k = std::min(kUnitProfileBands - 1, int(v * kUnitProfileBands));
    band_a[k] += alpha, band_ga[k] += gray * alpha;
  }
  double mean() const { return a > 0 ? ga / a : 0.0; }
  double contrast() const {
    const double m = mean();
    return m > 0 ? std::sqrt(std::max(0.0, gga / a - m * m)) / m : 0.0;
  }
  std::vector<double> profile() const {
    std::vector<double> p(kUnitProfileBands, -1.0);  // -1: the band holds no coverage
    const double m = mean();
    for (int k = 0; k < kUnitProfileBands; ++k)
      if (band_a[k] > 1e-3 * a && m > 0) p[size_t(k)] = band_ga[k] / band_a[k] / m;
    return p;
  }
};

int matching_view(const MaterialUnit& b, const UnitView& va, const std::string& b_name) {
  const Vec3 d = unit_direction(va.theta, va.phi);
  for (size_t j = 0; j < b.views.size(); ++j)
    if (glm::dot(d, b.directions[j]) > std::cos(radians(0.5f))) return int(j);
  throw InputError(b_name, "no view at theta " + compact_number(degrees(va.theta)) + ", phi " +
                               compact_number(degrees(va.phi)) + " to compare with");
}

UnitViewComparison compare_view(const MaterialUnit& a, int ia, const MaterialUnit& b, int ib, double mean_a,
                                double mean_b) {
  const Image& img = a.views[size_t(ia)].image;
  ViewSums sa, sb;
  double inter = 0, uni = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      // Image rows run top-down; texture v runs up from the root end.
      const float u = (float(x) + 0.5f) / float(img.width()),
                  v = 1.0f - (float(y) + 0.5f) / float(img.height());
      const GrayAlpha ta = a.texture.sample_level(ia, 0, u, v), tb = b.texture.sample_level(ib, 0, u, v);
      sa.add(ta.gray, ta.alpha, v);
      sb.add(tb.gray, tb.alpha, v);
      const bool ca = ta.alpha >= 0.5f, cb = tb.alpha >= 0.5f;
      inter += ca && cb, uni += ca || cb;
    }
  UnitViewComparison c;
  c.view_a = ia, c.view_b = ib;
  c.theta_deg = degrees(a.views[size_t(ia)].theta), c.phi_deg = degrees(a.views[size_t(ia)].phi);
  c.matte_iou = uni > 0 ? inter / uni : 1.0;
  c.coverage_ratio = sb.a > 0 ? sa.a / sb.a : 0.0;
  c.view_gray_ratio = sb.mean() > 0 && mean_a > 0 ? (sa.mean() / mean_a) / (sb.mean() / mean_b) : 0.0;
  c.contrast_a = sa.contrast(), c.contrast_b = sb.contrast();
  c.profile_a = sa.profile(), c.profile_b = sb.profile();
  int n = 0;
  for (int k = 0; k < kUnitProfileBands; ++k) {
    const double pa = c.profile_a[size_t(k)], pb = c.profile_b[size_t(k)];
    if (pa >= 0 && pb >= 0) c.profile_l1 += std::abs(pa - pb), ++n;
  }
  c.profile_l1 = n > 0 ? c.profile_l1 / n : 0.0;
  return c;
}

double unit_mean_gray(const MaterialUnit& u) {
  GraySums s;
  for (const UnitView& v : u.views) s.add(v.image);
  return s.mean(0.0);
}

double abs_log(double r) {
  return r > 0 ? std::abs(std::log(r)) : 0.0;
}

// Added to both contrasts before their ratio: a flat gray against a textured one is far apart,
// not undefined (a contrast of 0.01 is flat to the eye).
constexpr double kContrastFloor = 0.01;

}  // namespace

UnitComparison compare_units(const MaterialUnit& a, const MaterialUnit& b, const std::string& b_name) {
  PELT_CHECK(a.finalized() && b.finalized());
  const double mean_a = unit_mean_gray(a), mean_b = unit_mean_gray(b);
  UnitComparison out;
  for (size_t i = 0; i < a.views.size(); ++i) {
    const int j = matching_view(b, a.views[i], b_name);
    const UnitViewComparison c = compare_view(a, int(i), b, j, mean_a, mean_b);
    out.matte_iou += c.matte_iou;
    out.view_gray_log += abs_log(c.view_gray_ratio);
    out.contrast_log += abs_log((c.contrast_a + kContrastFloor) / (c.contrast_b + kContrastFloor));
    out.profile_l1 += c.profile_l1;
    out.views.push_back(c);
  }
  const double n = double(out.views.size());
  out.matte_iou /= n, out.view_gray_log /= n, out.contrast_log /= n, out.profile_l1 /= n;
  return out;
}

}  // namespace pelt
