#include <pelt/btf/compare.h>

#include <pelt/core/error.h>
#include <pelt/core/image.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace pelt {

double BtfCompareBin::ratio() const {
  return pairs ? std::exp(log_sum / double(pairs)) : std::numeric_limits<double>::quiet_NaN();
}
double BtfCompareBin::mean_abs_log() const {
  return pairs ? abs_log_sum / double(pairs) : std::numeric_limits<double>::quiet_NaN();
}
double BtfCompareBin::mean_a() const {
  return pairs ? a_sum / double(pairs) : std::numeric_limits<double>::quiet_NaN();
}
double BtfCompareBin::mean_b() const {
  return pairs ? b_sum / double(pairs) : std::numeric_limits<double>::quiet_NaN();
}
void BtfCompareBin::add(double a, double b) {
  const double l = std::log(a / b);
  ++pairs;
  log_sum += l, abs_log_sum += std::abs(l), a_sum += a, b_sum += b;
}

namespace {

bool same_direction(const HemiDirection& x, const HemiDirection& y) {
  constexpr float kTol = 0.01f;
  if (std::abs(x.theta_deg - y.theta_deg) > kTol) return false;
  if (x.theta_deg < kTol) return true;  // at the normal the azimuth means nothing
  const float d = std::fmod(std::abs(x.phi_deg - y.phi_deg), 360.0f);
  return std::min(d, 360.0f - d) <= kTol;
}

// For each direction of `from`, the index of the same direction in `to`, or -1.
std::vector<int> match(const std::vector<HemiDirection>& from, const std::vector<HemiDirection>& to) {
  std::vector<int> m(from.size(), -1);
  for (size_t i = 0; i < from.size(); ++i) {
    for (size_t j = 0; j < to.size(); ++j) {
      if (same_direction(from[i], to[j])) {
        m[i] = int(j);
        break;
      }
    }
  }
  return m;
}

// The luminance of a (view, light) pair, averaged over the texels.
double pair_luminance(const LowPassBtf& b, int view, int light) {
  double s = 0.0;
  for (int j = 0; j < b.k(); ++j) {
    for (int i = 0; i < b.k(); ++i) {
      const Vec3 c = b.sample(i, j, view, light);
      s += double(gray_from_rgb(c.x, c.y, c.z));
    }
  }
  return s / double(b.k() * b.k());
}

// |φ_l − φ_v| in [0, 180].
float relative_azimuth(const HemiDirection& v, const HemiDirection& l) {
  const float d = std::fmod(std::abs(l.phi_deg - v.phi_deg), 360.0f);
  return std::min(d, 360.0f - d);
}

std::string theta_label(float theta) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", double(theta));
  return buf;
}

std::vector<BtfCompareBin> azimuth_bins() {
  std::vector<BtfCompareBin> bins(5);
  const char* labels[5] = {"normal", "0-45", "45-90", "90-135", "135-180"};
  for (int i = 0; i < 5; ++i) bins[size_t(i)].label = labels[i];
  return bins;
}

std::vector<BtfCompareBin> sorted_bins(std::map<float, BtfCompareBin>& m) {
  std::vector<BtfCompareBin> out;
  for (auto& [theta, bin] : m) {
    bin.label = theta_label(theta);
    out.push_back(bin);
  }
  return out;
}

}  // namespace

BtfComparison compare_btfs(const LowPassBtf& a, const LowPassBtf& b, float floor) {
  PELT_CHECK(floor > 0.0f && std::isfinite(floor)) << "floor " << floor;
  BtfComparison r;
  r.floor = floor;
  r.overall.label = "all";
  r.by_azimuth = azimuth_bins();
  const std::vector<int> vm = match(a.views(), b.views()), lm = match(a.lights(), b.lights());
  r.common_views = size_t(std::count_if(vm.begin(), vm.end(), [](int i) { return i >= 0; }));
  r.common_lights = size_t(std::count_if(lm.begin(), lm.end(), [](int i) { return i >= 0; }));
  std::map<float, BtfCompareBin> by_light, by_view;
  for (size_t v = 0; v < vm.size(); ++v) {
    if (vm[v] < 0) continue;
    for (size_t l = 0; l < lm.size(); ++l) {
      if (lm[l] < 0) continue;
      double x = pair_luminance(a, int(v), int(l)), y = pair_luminance(b, vm[v], lm[l]);
      if (x < floor && y < floor) {
        ++r.skipped;
        continue;
      }
      if (x < floor || y < floor) ++r.clamped;
      x = std::max(x, double(floor)), y = std::max(y, double(floor));
      const HemiDirection& dv = a.views()[v];
      const HemiDirection& dl = a.lights()[l];
      r.overall.add(x, y);
      by_light[dl.theta_deg].add(x, y);
      by_view[dv.theta_deg].add(x, y);
      const bool normal = dv.theta_deg < 0.01f || dl.theta_deg < 0.01f;
      const float dphi = relative_azimuth(dv, dl);
      const size_t bin = normal ? 0 : 1 + std::min<size_t>(3, size_t(dphi / 45.0f));
      r.by_azimuth[bin].add(x, y);
    }
  }
  r.by_light_theta = sorted_bins(by_light);
  r.by_view_theta = sorted_bins(by_view);
  return r;
}

}  // namespace pelt
