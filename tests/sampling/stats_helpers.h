#pragma once
// Statistics and small meshes shared by the sampling tests.

#include <pelt/geometry/mesh.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace pelt::testing {

// Pearson's chi-square statistic of observed counts against expected counts.
inline double chi_square(const std::vector<double>& observed, const std::vector<double>& expected) {
  double x2 = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    const double d = observed[i] - expected[i];
    x2 += d * d / expected[i];
  }
  return x2;
}

// Upper critical value of chi-square with `dof` degrees of freedom at significance 0.001, by the
// Wilson-Hilferty approximation (within 1% for dof >= 10): a correct sampler exceeds it once in
// a thousand seeds.
inline double chi_square_critical_001(double dof) {
  const double z = 3.090232;  // standard normal quantile at 0.999
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// Kolmogorov-Smirnov statistic D of `samples` against the CDF `cdf`.
inline double ks_statistic(std::vector<double> samples, const std::function<double(double)>& cdf) {
  std::sort(samples.begin(), samples.end());
  const double n = double(samples.size());
  double d = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const double f = cdf(samples[i]);
    d = std::max({d, f - double(i) / n, double(i + 1) / n - f});
  }
  return d;
}
// The KS critical value at significance 0.001 for n samples (asymptotic: 1.949 / sqrt(n)).
inline double ks_critical_001(size_t n) {
  return 1.949 / std::sqrt(double(n));
}

// A fan of `k` thin triangles around the origin in the z = 0 plane whose angles, and so nearly
// their areas, grow as 1 : 2 : ... : k.
inline Mesh uneven_fan(int k) {
  RawMesh raw;
  raw.positions.push_back(Vec3(0));
  const float total = float(k) * float(k + 1) / 2.0f;
  float angle = 0;
  raw.positions.push_back(Vec3(1, 0, 0));
  for (int i = 1; i <= k; ++i) {
    angle += 1.5f * kPi * float(i) / total;  // the fan covers 270 degrees; wedge i spans i units
    raw.positions.push_back(Vec3(std::cos(angle), std::sin(angle), 0));
    raw.polygons.push_back({0, uint32_t(i), uint32_t(i + 1)});
  }
  return finalize_mesh(raw, "fan");
}

inline Mesh load_data_mesh(const char* name) {
  return load_mesh(std::string(PELT_DATA_DIR) + "/meshes/" + name);
}

}  // namespace pelt::testing
