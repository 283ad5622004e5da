// The Chiang et al. 2016 fibre of chiang_fibre.h: the lobes evaluated directly, their tables, and
// the fibre's albedo and asymmetry as a scatterer.
#include "chiang_fibre.h"

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>

namespace pelt {

namespace {

constexpr int kLobes = 4;
constexpr int kMpNodes = 181;     // θ in [−π/2, π/2], 1° apart
constexpr int kThetaNodes = 33;   // |θ| in [0, π/2]
constexpr int kPhiNodes = 65;     // φ in [0, π]
constexpr int kOffsetNodes = 96;  // quadrature nodes across the width (in γ_o, h = sin γ_o)
constexpr int kSphereNodes = 72;  // per axis, for the albedo and asymmetry
constexpr int kK = ChiangFibre::kAbsorptionNodes;
constexpr float kHalfPi = 0.5f * kPi;

// log I0(x), x >= 0: the power series below 12, the asymptotic expansion above.
double log_bessel_i0(double x) {
  if (x > 12.0)
    return x - 0.5 * std::log(2.0 * double(kPi) * x) + std::log1p(1.0 / (8.0 * x) + 9.0 / (128.0 * x * x));
  const double q = 0.25 * x * x;
  double term = 1.0, sum = 1.0;
  for (int k = 1; k < 64 && term > 1e-14 * sum; ++k) {
    term *= q / (double(k) * double(k));
    sum += term;
  }
  return std::log(sum);
}

// Unpolarised Fresnel reflectance of a dielectric of index eta entered at cos_i (in [0, 1]).
float fresnel_dielectric(float cos_i, float eta) {
  cos_i = std::clamp(cos_i, 0.0f, 1.0f);
  const float sin_t2 = (1.0f - cos_i * cos_i) / (eta * eta);
  if (sin_t2 >= 1.0f) return 1.0f;
  const float cos_t = std::sqrt(1.0f - sin_t2);
  const float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5f * (rs * rs + rp * rp);
}

// The logistic density of scale s restricted to [−π, π] and renormalised there.
float trimmed_logistic(float x, float s) {
  const float e = std::exp(-std::abs(x) / s);
  const float cdf_minus_pi = 1.0f / (1.0f + std::exp(kPi / s));
  return e / (s * (1.0f + e) * (1.0f + e)) / (1.0f - 2.0f * cdf_minus_pi);
}

float wrap_pi(float a) {
  a = std::fmod(a + kPi, 2.0f * kPi);
  if (a < 0.0f) a += 2.0f * kPi;
  return a - kPi;
}

// θ_i' = θ_i + lobe_shift of lobe p, as Blender 3.4's Cycles has it (hair_alpha_angles, α the
// node's Offset): R by +2α, TT by −α, TRT by −4α, the residual not at all.
float lobe_shift(int p, float alpha) {
  return p == 0 ? 2.0f * alpha : p == 1 ? -alpha : p == 2 ? -4.0f * alpha : 0.0f;
}

// An angle shifted past ±π/2 folded back (sin kept, cos taken positive, as Cycles does).
float fold(float theta) {
  if (theta > kHalfPi) return kPi - theta;
  if (theta < -kHalfPi) return -kPi - theta;
  return theta;
}

float roughness_variance(float beta) {
  beta = std::clamp(beta, 0.001f, 1.0f);
  const float m = 0.726f * beta + 0.812f * beta * beta + 3.7f * std::pow(beta, 20.0f);
  return m * m;
}

float roughness_scale(float beta) {
  beta = std::clamp(beta, 0.001f, 1.0f);
  return std::sqrt(kPi / 8.0f) * (0.265f * beta + 1.194f * beta * beta + 5.372f * std::pow(beta, 22.0f));
}

float absorption_node(int k) {
  const float u = float(k) / float(kK - 1);
  return ChiangFibre::kMaxAbsorption * u * u;
}

// Linear interpolation position of x in [0, hi] over n nodes.
void node_of(float x, float hi, int n, int& i, float& t) {
  const float u = std::clamp(x / hi, 0.0f, 1.0f) * float(n - 1);
  i = std::min(int(u), n - 2);
  t = u - float(i);
}

}  // namespace

ChiangFibre::ChiangFibre(float roughness, float radial_roughness, float ior, float alpha)
    : ior_(ior), alpha_(alpha), v_(roughness_variance(roughness)), s_(roughness_scale(radial_roughness)) {
  PELT_CHECK(ior > 1.0f && std::isfinite(roughness) && std::isfinite(radial_roughness))
      << "Chiang fibre: IOR " << ior << ", roughness " << roughness << ", " << radial_roughness;
  build_longitudinal();
  build_azimuthal();
  build_moments();
}

const ChiangFibre& ChiangFibre::shared(float roughness, float radial_roughness, float ior) {
  static std::mutex mutex;
  static std::map<std::tuple<float, float, float>, std::unique_ptr<ChiangFibre>> fibres;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = fibres[{roughness, radial_roughness, ior}];
  if (!slot) slot = std::make_unique<ChiangFibre>(roughness, radial_roughness, ior);
  return *slot;
}

float ChiangFibre::absorption_from_color(float c, float radial_roughness) {
  const float b = std::clamp(radial_roughness, 0.0f, 1.0f);
  const float d = 5.969f - 0.215f * b + 2.532f * b * b - 10.73f * b * b * b + 5.574f * b * b * b * b +
                  0.245f * b * b * b * b * b;
  const float x = std::log(std::clamp(c, 1e-4f, 1.0f)) / d;
  return x * x;
}

ChiangFibre::AbsorptionIndex ChiangFibre::absorption_index(float sigma_a) {
  AbsorptionIndex idx;
  const float u = std::sqrt(std::clamp(sigma_a, 0.0f, kMaxAbsorption) / kMaxAbsorption) * float(kK - 1);
  idx.k = std::min(int(u), kK - 2);
  idx.w = u - float(idx.k);
  return idx;
}

ChiangFibre::Angles ChiangFibre::angles(const Vec3& T, const Vec3& L, const Vec3& E) {
  Angles a;
  a.sin_i = std::clamp(glm::dot(T, L), -1.0f, 1.0f);
  a.sin_o = std::clamp(glm::dot(T, E), -1.0f, 1.0f);
  a.cos_i = std::sqrt(std::max(0.0f, 1.0f - a.sin_i * a.sin_i));
  a.cos_o = std::sqrt(std::max(0.0f, 1.0f - a.sin_o * a.sin_o));
  const Vec3 lp = L - a.sin_i * T, ep = E - a.sin_o * T;
  const float n = glm::length(lp) * glm::length(ep);
  // Signed, from E's projection to L's about T (h is measured on the matching side); along the
  // fibre the azimuth is undefined, and a right angle stands for it.
  a.phi = n > 1e-6f ? std::atan2(glm::dot(T, glm::cross(ep, lp)), glm::dot(ep, lp)) : kHalfPi;
  return a;
}

float ChiangFibre::longitudinal(int p, float sin_i, float cos_i, float sin_o, float cos_o) const {
  const float v = p == 0 ? v_ : p == 1 ? 0.25f * v_ : 4.0f * v_;
  const float d = lobe_shift(p, alpha_);
  const float si = sin_i * std::cos(d) + cos_i * std::sin(d);
  const float ci = std::abs(cos_i * std::cos(d) - sin_i * std::sin(d));
  // exp(−b) I0(a) / (2 v sinh(1/v)) in logarithms: 2 v sinh(1/v) = v e^{1/v} (1 − e^{−2/v}).
  const double a = double(ci) * double(cos_o) / double(v), b = double(si) * double(sin_o) / double(v);
  const double inv_v = 1.0 / double(v);
  return float(
      std::exp(log_bessel_i0(a) - b - inv_v - std::log(double(v)) - std::log1p(-std::exp(-2.0 * inv_v))));
}

float ChiangFibre::azimuthal(int p, float phi, float h, float sin_o, float cos_o, float sigma_a) const {
  const float eta = ior_;
  const float sin_t = sin_o / eta, cos_t = std::sqrt(std::max(0.0f, 1.0f - sin_t * sin_t));
  const float cos_go = std::sqrt(std::max(0.0f, 1.0f - h * h)),
              gamma_o = std::asin(std::clamp(h, -1.0f, 1.0f));
  const float sin_gt = std::clamp(h * cos_o / std::sqrt(eta * eta - sin_o * sin_o), -1.0f, 1.0f);
  const float cos_gt = std::sqrt(std::max(0.0f, 1.0f - sin_gt * sin_gt)), gamma_t = std::asin(sin_gt);
  const float f = fresnel_dielectric(cos_o * cos_go, eta);
  const float tr = std::exp(-sigma_a * 2.0f * cos_gt / std::max(cos_t, 1e-6f));
  float A = f;
  if (p >= 1) A = (1.0f - f) * (1.0f - f) * tr;
  if (p >= 2) A *= f * tr;
  if (p >= 3) A *= f * tr / std::max(1e-6f, 1.0f - f * tr);
  if (p == 3) return A / (2.0f * kPi);
  const float Phi = 2.0f * float(p) * gamma_t - 2.0f * gamma_o + float(p) * kPi;
  return A * trimmed_logistic(wrap_pi(phi - Phi), s_);
}

float ChiangFibre::lobe_at_offset(int p, const Vec3& T, const Vec3& L, const Vec3& E, float h,
                                  float sigma_a) const {
  const Angles a = angles(T, L, E);
  return longitudinal(p, a.sin_i, a.cos_i, a.sin_o, a.cos_o) *
         azimuthal(p, a.phi, h, a.sin_o, a.cos_o, sigma_a);
}

float ChiangFibre::at_offset(const Vec3& T, const Vec3& L, const Vec3& E, float h, float sigma_a) const {
  float s = 0.0f;
  for (int p = 0; p < kLobes; ++p) s += lobe_at_offset(p, T, L, E, h, sigma_a);
  return s;
}

// ---- tables ----

void ChiangFibre::build_longitudinal() {
  mp_.resize(size_t(kLobes) * kMpNodes * kMpNodes);
  for (int p = 0; p < kLobes; ++p) {
    for (int i = 0; i < kMpNodes; ++i) {
      const float ti = -kHalfPi + kPi * float(i) / float(kMpNodes - 1);
      for (int o = 0; o < kMpNodes; ++o) {
        const float to = -kHalfPi + kPi * float(o) / float(kMpNodes - 1);
        // The table is over the shifted θ_i', so it is the unshifted lobe there.
        const float v = p == 0 ? v_ : p == 1 ? 0.25f * v_ : 4.0f * v_;
        const double a = std::abs(std::cos(double(ti))) * std::cos(double(to)) / double(v);
        const double b = std::sin(double(ti)) * std::sin(double(to)) / double(v);
        const double inv_v = 1.0 / double(v);
        mp_[(size_t(p) * kMpNodes + size_t(i)) * kMpNodes + size_t(o)] = float(std::exp(
            log_bessel_i0(a) - b - inv_v - std::log(double(v)) - std::log1p(-std::exp(-2.0 * inv_v))));
      }
    }
  }
}

void ChiangFibre::build_azimuthal() {
  const size_t per_k = size_t(kThetaNodes) * kPhiNodes;
  np_.assign(size_t(kLobes) * kK * per_k, 0.0f);
  parallel_for(size_t(kLobes * kK), 1, [&](size_t b, size_t e) {
    for (size_t job = b; job < e; ++job) {
      const int p = int(job) / kK, k = int(job) % kK;
      if (p == 0 && k > 0) continue;  // R does not absorb: node 0 only
      const float sigma = absorption_node(k);
      float* out = np_.data() + (size_t(p) * kK + size_t(k)) * per_k;
      for (int t = 0; t < kThetaNodes; ++t) {
        const float to = std::min(kHalfPi * float(t) / float(kThetaNodes - 1), radians(89.5f));
        const float so = std::sin(to), co = std::cos(to);
        for (int j = 0; j < kPhiNodes; ++j) {
          if (p == 3 && j > 0) {  // the residual is flat in φ
            out[size_t(t) * kPhiNodes + size_t(j)] = out[size_t(t) * kPhiNodes];
            continue;
          }
          const float phi = kPi * float(j) / float(kPhiNodes - 1);
          double sum = 0.0;
          for (int q = 0; q < kOffsetNodes; ++q) {  // ½ ∫ dh, h = sin γ, dh = cos γ dγ
            const float g = -kHalfPi + kPi * (float(q) + 0.5f) / float(kOffsetNodes);
            sum += double(std::cos(g)) * double(azimuthal(p, phi, std::sin(g), so, co, sigma));
          }
          out[size_t(t) * kPhiNodes + size_t(j)] = float(0.5 * sum * double(kPi) / kOffsetNodes);
        }
      }
    }
  });
}

float ChiangFibre::longitudinal_table(int p, float theta_i, float theta_o) const {
  const float ti = fold(theta_i + lobe_shift(p, alpha_));
  int i, o;
  float wi, wo;
  node_of(ti + kHalfPi, kPi, kMpNodes, i, wi);
  node_of(theta_o + kHalfPi, kPi, kMpNodes, o, wo);
  const float* m = mp_.data() + size_t(p) * kMpNodes * kMpNodes;
  const auto at = [&](int a, int c) { return m[size_t(a) * kMpNodes + size_t(c)]; };
  return (at(i, o) * (1 - wo) + at(i, o + 1) * wo) * (1 - wi) +
         (at(i + 1, o) * (1 - wo) + at(i + 1, o + 1) * wo) * wi;
}

float ChiangFibre::azimuthal_table(int p, float abs_theta_o, float phi, const AbsorptionIndex& idx) const {
  int t, j;
  float wt, wj;
  node_of(abs_theta_o, kHalfPi, kThetaNodes, t, wt);
  node_of(phi, kPi, kPhiNodes, j, wj);
  const size_t per_k = size_t(kThetaNodes) * kPhiNodes;
  const auto plane = [&](int k) {
    const float* n = np_.data() + (size_t(p) * kK + size_t(k)) * per_k;
    const auto at = [&](int a, int c) { return n[size_t(a) * kPhiNodes + size_t(c)]; };
    return (at(t, j) * (1 - wj) + at(t, j + 1) * wj) * (1 - wt) +
           (at(t + 1, j) * (1 - wj) + at(t + 1, j + 1) * wj) * wt;
  };
  if (p == 0) return plane(0);
  return plane(idx.k) * (1.0f - idx.w) + plane(idx.k + 1) * idx.w;
}

float ChiangFibre::averaged_from_angles(const Angles& a, const AbsorptionIndex& idx, int only_lobe) const {
  const float ti = std::atan2(a.sin_i, a.cos_i), to = std::atan2(a.sin_o, a.cos_o);
  float s = 0.0f;
  for (int p = 0; p < kLobes; ++p) {
    if (only_lobe >= 0 && p != only_lobe) continue;
    s += longitudinal_table(p, ti, to) * azimuthal_table(p, std::abs(to), std::abs(a.phi), idx);
  }
  return s;
}

float ChiangFibre::width_averaged(const Vec3& T, const Vec3& L, const Vec3& E, float sigma_a) const {
  return averaged_from_angles(angles(T, L, E), absorption_index(sigma_a), -1);
}

float ChiangFibre::lobe_averaged(int p, const Vec3& T, const Vec3& L, const Vec3& E, float sigma_a) const {
  return averaged_from_angles(angles(T, L, E), absorption_index(sigma_a), p);
}

Vec3 ChiangFibre::width_averaged(const Vec3& T, const Vec3& L, const Vec3& E,
                                 const AbsorptionIndex idx[3]) const {
  const Angles a = angles(T, L, E);
  const float ti = std::atan2(a.sin_i, a.cos_i), to = std::atan2(a.sin_o, a.cos_o), ato = std::abs(to);
  float m[kLobes];
  for (int p = 0; p < kLobes; ++p) m[p] = longitudinal_table(p, ti, to);
  const float r = m[0] * azimuthal_table(0, ato, std::abs(a.phi), idx[0]);
  Vec3 out(r);
  for (int c = 0; c < 3; ++c) {
    for (int p = 1; p < kLobes; ++p) out[c] += m[p] * azimuthal_table(p, ato, std::abs(a.phi), idx[c]);
  }
  return out;
}

// ---- the fibre as a scatterer ----

void ChiangFibre::build_moments() {
  alb_.assign(size_t(kK) * kThetaNodes, 0.0f);
  asym_.assign(size_t(kK) * kThetaNodes, 0.0f);
  parallel_for(size_t(kK), 1, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      const AbsorptionIndex idx{std::min(int(k), kK - 2), int(k) == kK - 1 ? 1.0f : 0.0f};
      for (int t = 0; t < kThetaNodes; ++t) {
        const float ti = std::min(kHalfPi * float(t) / float(kThetaNodes - 1), radians(89.0f));
        Angles a;
        a.sin_i = std::sin(ti), a.cos_i = std::cos(ti);
        double power = 0.0, moment = 0.0;
        for (int i = 0; i < kSphereNodes; ++i) {  // θ_o in (−π/2, π/2)
          const float to = -kHalfPi + kPi * (float(i) + 0.5f) / float(kSphereNodes);
          a.sin_o = std::sin(to), a.cos_o = std::cos(to);
          for (int j = 0; j < kSphereNodes; ++j) {  // φ in (0, π), doubled by symmetry
            a.phi = kPi * (float(j) + 0.5f) / float(kSphereNodes);
            const double w = double(averaged_from_angles(a, idx, -1)) * double(a.cos_o) * double(a.cos_o);
            power += w;
            moment -= w * double(a.cos_i * a.cos_o * std::cos(a.phi) + a.sin_i * a.sin_o);
          }
        }
        alb_[k * kThetaNodes + size_t(t)] = float(power);  // normalised below
        asym_[k * kThetaNodes + size_t(t)] = power > 0.0 ? float(moment / power) : 0.0f;
      }
    }
  });
  // The white fibre's power out (node k = 0) sets the scale: ω = 1 without absorption at every θ_i.
  // (In the model itself the ratio of power out to power intercepted is 1 only near normal
  // incidence — 1.00–1.04 up to θ_i = 45° — and grows towards grazing light, where d'Eon's M_p,
  // normalised over θ_i, spreads more light than cos θ_i intercepts: power_ratio.)
  for (int t = kThetaNodes - 1; t >= 0; --t) {
    const float white = alb_[size_t(t)];
    for (int k = 0; k < kK; ++k) {
      float& a = alb_[size_t(k) * kThetaNodes + size_t(t)];
      a = white > 0.0f ? std::min(1.0f, a / white) : 0.0f;
    }
  }
}

float ChiangFibre::power_ratio(float abs_sin_ti) const {
  const float ti = std::min(std::asin(std::clamp(abs_sin_ti, 0.0f, 1.0f)), radians(89.0f));
  Angles a;
  a.sin_i = std::sin(ti), a.cos_i = std::cos(ti);
  double power = 0.0;
  for (int i = 0; i < kSphereNodes; ++i) {
    const float to = -kHalfPi + kPi * (float(i) + 0.5f) / float(kSphereNodes);
    a.sin_o = std::sin(to), a.cos_o = std::cos(to);
    for (int j = 0; j < kSphereNodes; ++j) {
      a.phi = kPi * (float(j) + 0.5f) / float(kSphereNodes);
      power += double(averaged_from_angles(a, AbsorptionIndex{}, -1)) * double(a.cos_o) * double(a.cos_o);
    }
  }
  return float(power * double(kPi / kSphereNodes) * double(kPi / kSphereNodes) * 2.0 / double(a.cos_i));
}

// A [k][t] table over the absorption index and |θ_i|, interpolated in both.
float ChiangFibre::lookup(const std::vector<float>& table, float abs_sin_ti, const AbsorptionIndex& idx) {
  int t;
  float w;
  node_of(std::asin(std::clamp(abs_sin_ti, 0.0f, 1.0f)), kHalfPi, kThetaNodes, t, w);
  const auto at = [&](int k) {
    return table[size_t(k) * kThetaNodes + size_t(t)] * (1 - w) +
           table[size_t(k) * kThetaNodes + size_t(t) + 1] * w;
  };
  return at(idx.k) * (1.0f - idx.w) + at(idx.k + 1) * idx.w;
}

float ChiangFibre::albedo(float abs_sin_ti, const AbsorptionIndex& idx) const {
  return lookup(alb_, abs_sin_ti, idx);
}

float ChiangFibre::asymmetry(float abs_sin_ti, const AbsorptionIndex& idx) const {
  return lookup(asym_, abs_sin_ti, idx);
}

}  // namespace pelt
