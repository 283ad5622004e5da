// The offline strand renderer of strands.h: opacity shadow maps per light, analytic-coverage
// fibre fragments, front-to-back compositing per pixel, fibre shading for many lights (Chiang et
// al.'s hair fibre, chiang_fibre.h, with forward and multiple scattering; an energy-conserving
// Lambertian-cylinder model with multiple scattering; or Kajiya–Kay).
#include <pelt/strands/strands.h>

#include "chiang_fibre.h"

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace pelt {

// ---- the fibre models ----
//
// FibreModel::Lambert, derived here (units: a light of colour c gives a white Lambertian plane
// facing it the radiance c, so its irradiance is π c).
//
// Single scattering. A fibre is a cylinder of radius r with a Lambertian surface of albedo a.
// Let the light make the angle θ_L with the tangent T, and ψ be the azimuth between the light's
// and the eye's projections onto the plane normal to T. The surface normal at azimuth φ sees
// the irradiance π c sinθ_L max(0, cos(φ − φ_L)); its radiance is a c sinθ_L max(0, cos(φ − φ_L)).
// Averaged over the fibre's projected width (the width element at φ is r cos(φ − φ_E) dφ out of
// 2r, over the visible half), the fibre's radiance is
//   a c sinθ_L · ∫ max(0, cos(φ − ψ)) max(0, cos φ) dφ / 2 = a c sinθ_L ((π − ψ) cos ψ + sin ψ) / 4,
// about a third of Kajiya–Kay's a c sinθ_L on average over ψ (its mean over ψ is a c sinθ_L / π).
// Energy: the fibre intercepts 2r π c sinθ_L per unit length; integrating the radiance times the
// projected width 2r sinθ_E over all eye directions gives back exactly a times that.
// The fibre's surface also reflects specularly (the R lobe): the Kajiya–Kay lobe
// (1 − (T·H)²)^(n/2) keeps its shape but is normalised, per θ_L, to carry the share F_R of the
// intercepted light, F_R = 0.075 the Fresnel reflectance of a dielectric fibre of index 1.55
// averaged across its width (the IOR the references give Principled Hair); the Lambertian part
// carries (1 − F_R) a. Shadowed light passes a fibre with the share 1 − fiber_opacity (forward
// scattering, as transmittance in the shadow maps), so a fibre's scattering is weighted by
// fiber_opacity: of the light reaching it, a fibre of albedo 1 sends on (1 − o) forwards, o F_R
// specularly and o (1 − F_R) diffusely — never more than it receives.
//
// The fibre's albedo a is the strand's albedo. (Reading it instead as the colour of a thick
// layer of fibres, as Cycles' Principled Hair reads its "Color", and inverting Hapke's diffuse
// reflectance A = (1 − γ) / (1 + γ), γ = √(1 − a), doubles a for dark fur; checked against a
// Cycles acquisition of the same patch (docs/btf.md) that made the BTF three times too bright,
// while a = albedo lands within 15 % of its total.)
//
// Multiple scattering (order two and higher). The patch is read as a layer of isotropically
// scattering medium of single-scattering albedo a over its base (made anisotropic below). For a
// thick layer, lit by c from μ0 = cos θ_light and seen from μ = cos θ_view against the base's
// normal, Chandrasekhar's reflection function gives the radiance
// (a c / 4) μ0 / (μ0 + μ) H(μ0) H(μ), of which (a c / 4) μ0 / (μ0 + μ) is single scattering; with
// Hapke's closed form of the H function, H(μ) = (1 + 2μ) / (1 + 2γμ), γ = √(1 − a), the multiply
// scattered part is
//   M = (a c / 4) μ0 / (μ0 + μ) (H(μ0) H(μ) − 1).
// A layer of finite density scatters only the share 1 − T of the light, T = the transmittance of
// the light down to the base through the patch's fibres spread evenly (exp(−τ), τ = their
// projected area along the light × fiber_opacity / the period's area across the beam), so
// M (1 − T) is added to every fibre fragment of the patch (shadowed or not: it is diffuse light).
// M → 0 as a → 0 (it is of order a²) and grows with density through 1 − T. A lone tuft (no base
// plane, Ortho framing) gets no multiple scattering: its fibres are few.
//
// The fibres do not scatter isotropically, and they scatter more than a. Of the light a fibre
// intercepts it sends out ω = (1 − F_R) a + F_R (the white furnace of single()): the cylinder's
// share and the R lobe's. The cylinder sends light back towards where it came from: its asymmetry
// g_d, the mean cosine of the scattering angle Θ (cos Θ = −L·E) over the light it scatters, is
// found thus. With T = z, the radiance a c sinθ_L f(ψ) / 4, f(ψ) = (π − ψ) cos ψ + sin ψ, is seen
// over the width sinθ_E, so the power scattered towards E goes as f(ψ) sin²θ_E dθ_E dψ.
// L·E = sinθ_L sinθ_E cos ψ + cosθ_L cosθ_E; the second term averages to 0 (odd about θ_E = π/2),
// the mean of sinθ_E over sin²θ_E dθ_E is (4/3) / (π/2) = 8 / (3π), and the mean of cos ψ over
// f(ψ) dψ on [0, π] is (π² / 4) / 4 = π² / 16, so
//   g_d = −sinθ_L (8 / (3π)) (π² / 16) = −(π/6) sinθ_L
// (−0.52 for a light across the fibre, 0 along it). The R lobe's g_r has no closed form; it is
// tabulated with its normalisation (−0.31 across the fibre, 0.85 at 10° from it: the specular
// cone turns forwards as the light comes along the fibre). The fibre's g = ((1 − F_R) a g_d +
// F_R g_r) / ω. The light the fibre lets pass (1 − fiber_opacity) goes straight on and is not
// counted as extinction (neither in the shadow maps nor in τ): that is the similarity relation
// applied to its forward peak already, so g is the phase function of all that τ counts. g_d and
// g_r are taken over the fibres weighted by the light each intercepts (its projected area along
// the light; g_d is linear in sinθ_L, so its layer value is −(π/6) times the weighted mean
// sinθ_L). The similarity relation (van de Hulst) replaces the layer by an isotropically
// scattering one that diffuses light alike: albedo ω' = ω (1 − g) / (1 − ω g), optical depth
// τ' = τ (1 − ω g) (so that (1 − ω') τ' = (1 − ω) τ); M is taken at ω' with 1 − T = 1 − exp(−τ').
// These fibres back-scatter (g < 0), so ω' > ω: fur lit from overhead has g_d ≈ −0.42 and
// g_r ≈ 0.10, and a = 0.5 becomes ω = 0.54, g = −0.35, ω' = 0.61. A black fibre keeps the R lobe's
// share: M(F_R), under 0.001.

namespace {

constexpr float kFresnelR = FibreScattering::kFresnel;
constexpr int kLobeNodes = 33;  // R-lobe normalisation nodes over θ_L = acos |T·L| in [0, π/2]

float r_lobe(float TH, float shininess) {
  return std::pow(std::max(0.0f, 1.0f - TH * TH), 0.5f * shininess);
}

}  // namespace

FibreScattering::FibreScattering(float shininess) : shininess_(shininess) {
  // norm_[k] = π sinθ_L / ∫ lobe sin²θ_E dθ_E dφ_E at θ_L = (π/2) k / (kLobeNodes − 1), T = z.
  constexpr int NT = 96, NP = 48;
  norm_.resize(kLobeNodes);
  asym_.resize(kLobeNodes);
  for (int k = 0; k < kLobeNodes; ++k) {
    const float theta = std::max(float(k), 0.1f) / float(kLobeNodes - 1) * 0.5f * kPi;
    const float c = std::cos(theta), s = std::sin(theta);
    const Vec3 L(s, 0.0f, c);
    double sum = 0.0, moment = 0.0;
    for (int i = 0; i < NT; ++i) {
      const float te = (float(i) + 0.5f) * kPi / float(NT), ste = std::sin(te);
      for (int j = 0; j < NP; ++j) {  // φ in [0, π], doubled by symmetry
        const float pe = (float(j) + 0.5f) * kPi / float(NP);
        const Vec3 E(ste * std::cos(pe), ste * std::sin(pe), std::cos(te));
        const Vec3 H = normalize_or(L + E, E);
        const double w = double(r_lobe(H.z, shininess)) * ste * ste;
        sum += w, moment -= w * double(glm::dot(L, E));
      }
    }
    asym_[size_t(k)] = sum > 0.0 ? float(moment / sum) : 0.0f;
    const double integral = sum * (kPi / NT) * (kPi / NP) * 2.0;
    norm_[size_t(k)] = integral > 0.0 ? float(kPi * s / integral) : 0.0f;
  }
}

float FibreScattering::lambert_cylinder(const Vec3& T, const Vec3& L, const Vec3& E) {
  const Vec3 lp = L - glm::dot(T, L) * T, ep = E - glm::dot(T, E) * T;
  const float sl = glm::length(lp), se = glm::length(ep);
  if (!(sl > 1e-6f)) return 0.0f;
  if (!(se > 1e-6f)) return sl / kPi;  // seen along the fibre: the mean over ψ
  const float c = std::clamp(glm::dot(lp, ep) / (sl * se), -1.0f, 1.0f);
  const float psi = std::acos(c);
  return sl * ((kPi - psi) * c + std::sqrt(std::max(0.0f, 1.0f - c * c))) * 0.25f;
}

float FibreScattering::specular(const Vec3& T, const Vec3& L, const Vec3& E) const {
  const float x = std::acos(std::min(std::abs(glm::dot(T, L)), 1.0f)) / (0.5f * kPi) * float(kLobeNodes - 1);
  const int k = std::min(int(x), kLobeNodes - 2);
  const float t = x - float(k);
  const float norm = norm_[size_t(k)] * (1.0f - t) + norm_[size_t(k) + 1] * t;
  return kFresnelR * norm * r_lobe(glm::dot(T, normalize_or(L + E, E)), shininess_);
}

float FibreScattering::specular_asymmetry(float abs_cos_tl) const {
  const float x = std::acos(std::clamp(abs_cos_tl, 0.0f, 1.0f)) / (0.5f * kPi) * float(kLobeNodes - 1);
  const int k = std::min(int(x), kLobeNodes - 2);
  const float t = x - float(k);
  return asym_[size_t(k)] * (1.0f - t) + asym_[size_t(k) + 1] * t;
}

float FibreScattering::single(const Vec3& T, const Vec3& L, const Vec3& E, float a) const {
  return (1.0f - kFresnelR) * a * lambert_cylinder(T, L, E) + specular(T, L, E);
}

float FibreScattering::similar_albedo(float a, float g) {
  a = std::clamp(a, 0.0f, 1.0f), g = std::clamp(g, -1.0f, 1.0f);
  const float d = 1.0f - a * g;
  return d > 0.0f ? std::clamp(a * (1.0f - g) / d, 0.0f, 1.0f) : a;  // d = 0 only at a = g = 1
}

float FibreScattering::cylinder_asymmetry(float sin_tl) {
  return -kPi / 6.0f * std::clamp(sin_tl, 0.0f, 1.0f);
}

float FibreScattering::fibre_albedo(float a) {
  return (1.0f - kFresnelR) * a + kFresnelR;
}

float FibreScattering::fibre_asymmetry(float a, float diffuse_g, float specular_g) {
  return ((1.0f - kFresnelR) * a * diffuse_g + kFresnelR * specular_g) / fibre_albedo(a);
}

float FibreScattering::multiple(float a, float g, float mu0, float mu, float layer_depth) {
  const float depth =
      std::max(0.0f, layer_depth) * (1.0f - std::clamp(a, 0.0f, 1.0f) * std::clamp(g, -1.0f, 1.0f));
  return multiple(similar_albedo(a, g), mu0, mu, 1.0f - std::exp(-depth));
}

float FibreScattering::multiple(float a, float mu0, float mu, float layer_opacity) {
  if (!(mu0 > 0.0f && mu > 0.0f && a > 0.0f)) return 0.0f;
  const float g = std::sqrt(std::max(0.0f, 1.0f - std::min(a, 1.0f)));
  const float h0 = (1.0f + 2.0f * mu0) / (1.0f + 2.0f * g * mu0),
              h = (1.0f + 2.0f * mu) / (1.0f + 2.0f * g * mu);
  return 0.25f * a * mu0 / (mu0 + mu) * (h0 * h - 1.0f) * std::clamp(layer_opacity, 0.0f, 1.0f);
}

const char* fibre_model_name(FibreModel model) {
  switch (model) {
    case FibreModel::KajiyaKay:
      return "kajiya-kay";
    case FibreModel::Chiang:
      return "chiang";
    case FibreModel::Lambert:
      break;
  }
  return "lambert";
}

FibreModel parse_fibre_model(const std::string& name) {
  if (name == "lambert") return FibreModel::Lambert;
  if (name == "kajiya-kay") return FibreModel::KajiyaKay;
  if (name == "chiang") return FibreModel::Chiang;
  throw UsageError("unknown fibre model '" + name + "' (choose chiang, kajiya-kay or lambert)");
}

namespace {

// The strands as flat arrays: points numbered strand after strand, segment k joins points
// seg[k] and seg[k] + 1.
struct Flat {
  std::vector<Vec3> pos;
  std::vector<float> rad;
  std::vector<Vec3> tan;
  std::vector<uint32_t> seg;
  std::vector<uint32_t> seg_strand;
  std::vector<Vec3> albedo;
};

Flat flatten(const StrandPatch& patch) {
  Flat f;
  const size_t np = patch.point_count();
  check_allocation(checked_mul(np, 64), "the strands of a patch");
  f.pos.reserve(np), f.rad.reserve(np), f.tan.reserve(np);
  for (size_t si = 0; si < patch.strands.size(); ++si) {
    const Strand& s = patch.strands[si];
    PELT_CHECK(s.points.size() >= 2 && s.radius.size() == s.points.size())
        << "strand " << si << ": " << s.points.size() << " points, " << s.radius.size() << " radii";
    const auto base = uint32_t(f.pos.size());
    const size_t n = s.points.size();
    for (size_t k = 0; k < n; ++k) {
      PELT_CHECK(all_finite(s.points[k]) && s.radius[k] > 0.0f) << "strand " << si << " point " << k;
      f.pos.push_back(s.points[k]);
      f.rad.push_back(s.radius[k]);
      const Vec3 d = s.points[std::min(k + 1, n - 1)] - s.points[k == 0 ? 0 : k - 1];
      f.tan.push_back(normalize_or(d, Vec3(0, 0, 1)));
    }
    for (size_t k = 0; k + 1 < n; ++k) {
      f.seg.push_back(base + uint32_t(k));
      f.seg_strand.push_back(uint32_t(si));
    }
    f.albedo.push_back(s.albedo);
  }
  return f;
}

// ---- self-shadowing: one opacity shadow map per light ----

struct ShadowGrid {
  bool periodic = false;
  float period = 0.0f;
  Vec3 l, a, b;
  float amin = 0, bmin = 0, cell = 1;
  int res = 1, layers = 1;
  float dmin = 0, dmax = 1;

  // Grid coordinates (cell centres at i + 0.5) and layer coordinate (0 = nearest the light).
  void map(const Vec3& p, float& x, float& y, float& f) const {
    float d;
    if (periodic) {
      x = (p.x - p.z * l.x / l.z) / period * float(res);
      y = (p.y - p.z * l.y / l.z) / period * float(res);
      d = p.z;
    } else {
      x = (glm::dot(p, a) - amin) / cell;
      y = (glm::dot(p, b) - bmin) / cell;
      d = glm::dot(p, l);
    }
    f = (dmax - d) / (dmax - dmin) * float(layers - 1);
  }
  int wrap(int i) const {
    if (periodic) {
      i %= res;
      return i < 0 ? i + res : i;
    }
    return std::clamp(i, 0, res - 1);
  }
};

// Sets the transmittance of every point, and of the ground cells, to `value`.
void fill_transmittance(size_t np, float* point_t, float* ground_t, int ground_res, size_t stride,
                        float value) {
  for (size_t i = 0; i < np; ++i) point_t[i * stride] = value;
  for (int i = 0; i < ground_res * ground_res; ++i) ground_t[size_t(i) * stride] = value;
}

// The grid of one light: across it the light's view of the patch (sheared and wrapping for
// periodic patches, an orthographic window around the strands else), along it depth slices
// spanning the strands.
ShadowGrid make_shadow_grid(const Flat& f, float period, const Vec3& l, const StrandRenderOptions& opt,
                            int ground_res, float maxr) {
  const bool periodic = period > 0.0f;
  ShadowGrid g;
  g.periodic = periodic, g.period = period, g.l = l;
  g.layers = std::max(2, opt.shadow_layers);
  // A periodic grid slices by height, and a point reads the depth kBias slices nearer the light
  // than itself (point_optical_depth), so the fibres within kBias slices of height of it do not
  // shadow it. Along a light at θ that slab is 1 / cos θ times as long: with fixed slices a
  // grazing light skipped up to four times the occluders an overhead light skipped (at θ = 75°),
  // which lit the patch too brightly there. Slices cos θ times as thin keep the skipped slab the
  // same length along every light (that of the overhead light); at most 16 times as many.
  if (periodic) g.layers = std::min(16 * g.layers, int(std::ceil(float(g.layers) / l.z)));
  g.res = std::max(4, opt.shadow_resolution);
  if (periodic) g.res = ground_res;
  if (!periodic) {
    orthonormal_basis(l, g.a, g.b);
    float a0 = 1e30f, a1 = -1e30f, b0 = 1e30f, b1 = -1e30f;
    for (const Vec3& p : f.pos) {
      const float pa = glm::dot(p, g.a), pb = glm::dot(p, g.b);
      a0 = std::min(a0, pa), a1 = std::max(a1, pa), b0 = std::min(b0, pb), b1 = std::max(b1, pb);
    }
    const float ext = std::max(a1 - a0, b1 - b0) + 2.0f * maxr + 1e-6f;
    g.cell = ext / float(g.res - 2);
    g.amin = 0.5f * (a0 + a1) - 0.5f * float(g.res) * g.cell;
    g.bmin = 0.5f * (b0 + b1) - 0.5f * float(g.res) * g.cell;
  }
  g.dmin = 1e30f, g.dmax = -1e30f;
  for (const Vec3& p : f.pos) {
    const float d = periodic ? p.z : glm::dot(p, l);
    g.dmin = std::min(g.dmin, d), g.dmax = std::max(g.dmax, d);
  }
  g.dmin -= maxr + 1e-4f, g.dmax += maxr + 1e-4f;
  return g;
}

// Adds `w` to the density grid (layout [layer][y][x]) at grid position (x, y, layer fl),
// trilinearly.
void deposit(const ShadowGrid& g, std::vector<float>& dens, float x, float y, float fl, float w) {
  const int R = g.res, S = g.layers;
  x -= 0.5f, y -= 0.5f;
  const float xf = std::floor(x), yf = std::floor(y), ff = std::floor(fl);
  const float tx = x - xf, ty = y - yf, tf = fl - ff;
  const int x0 = g.wrap(int(xf)), x1 = g.wrap(int(xf) + 1), y0 = g.wrap(int(yf)), y1 = g.wrap(int(yf) + 1);
  const int k0 = std::clamp(int(ff), 0, S - 1), k1 = std::clamp(int(ff) + 1, 0, S - 1);
  const float wk[2] = {1.0f - tf, tf};
  const int kk[2] = {k0, k1};
  for (int q = 0; q < 2; ++q) {
    float* L = dens.data() + size_t(kk[q]) * R * R;
    const float ww = w * wk[q];
    L[size_t(y0) * R + x0] += ww * (1 - tx) * (1 - ty);
    L[size_t(y0) * R + x1] += ww * tx * (1 - ty);
    L[size_t(y1) * R + x0] += ww * (1 - tx) * ty;
    L[size_t(y1) * R + x1] += ww * tx * ty;
  }
}

// The fibres' optical depth from the light: every segment's projected area (times the fibre
// opacity) deposited along it, then summed over the layers, so that layer k holds layers 0..k.
std::vector<float> optical_depth_grid(const Flat& f, const ShadowGrid& g, const StrandRenderOptions& opt) {
  const int R = g.res, S = g.layers;
  std::vector<float> dens(size_t(R) * R * S, 0.0f);  // [layer][y][x]
  const float cell_area =
      g.periodic ? (g.period / float(R)) * (g.period / float(R)) * g.l.z : g.cell * g.cell;
  for (size_t k = 0; k < f.seg.size(); ++k) {
    const uint32_t i0 = f.seg[k];
    const Vec3 p0 = f.pos[i0], p1 = f.pos[i0 + 1];
    const float area = (f.rad[i0] + f.rad[i0 + 1]) * glm::length(glm::cross(p1 - p0, g.l));
    const float rho = opt.fiber_opacity * area / cell_area;
    if (!(rho > 0.0f)) continue;
    float x0, y0, f0, x1, y1, f1;
    g.map(p0, x0, y0, f0);
    g.map(p1, x1, y1, f1);
    const float span = std::max({std::abs(x1 - x0), std::abs(y1 - y0), std::abs(f1 - f0)});
    const int n = 1 + std::min(4096, int(std::ceil(2.0f * span)));
    for (int j = 0; j < n; ++j) {
      const float t = (float(j) + 0.5f) / float(n);
      deposit(g, dens, x0 + t * (x1 - x0), y0 + t * (y1 - y0), f0 + t * (f1 - f0), rho / float(n));
    }
  }
  for (int k = 1; k < S; ++k) {
    float* cur = dens.data() + size_t(k) * R * R;
    const float* prev = cur - size_t(R) * R;
    for (size_t i = 0; i < size_t(R) * R; ++i) cur[i] += prev[i];
  }
  return dens;
}

// The optical depth between point p and the light, read from the cumulative grid a little
// nearer the light than p (kBias layers), so a fibre does not shadow itself.
float point_optical_depth(const ShadowGrid& g, const std::vector<float>& dens, const Vec3& p) {
  constexpr float kBias = 2.0f;
  const int R = g.res, S = g.layers;
  float x, y, fl;
  g.map(p, x, y, fl);
  fl -= kBias;
  if (!(fl > -1.0f)) return 0.0f;
  x -= 0.5f, y -= 0.5f;
  const float xf = std::floor(x), yf = std::floor(y);
  const float tx = x - xf, ty = y - yf;
  const int x0 = g.wrap(int(xf)), x1 = g.wrap(int(xf) + 1), y0 = g.wrap(int(yf)), y1 = g.wrap(int(yf) + 1);
  auto at = [&](int k) {
    if (k < 0) return 0.0f;
    const float* L = dens.data() + size_t(std::min(k, S - 1)) * R * R;
    return (L[size_t(y0) * R + x0] * (1 - tx) + L[size_t(y0) * R + x1] * tx) * (1 - ty) +
           (L[size_t(y1) * R + x0] * (1 - tx) + L[size_t(y1) * R + x1] * tx) * ty;
  };
  const float ff = std::floor(fl);
  const int k = int(ff);
  const float tf = fl - ff;
  return at(k) * (1.0f - tf) + at(k + 1) * tf;
}

// Fills transmittance (stride `stride`) of every point, and of the ground cells for periodic
// patches, for one light.
void shadow_light(const Flat& f, float period, const StrandLight& light, const StrandRenderOptions& opt,
                  float* point_t, float* ground_t, int ground_res, size_t stride) {
  const size_t np = f.pos.size();
  const Vec3 l = glm::normalize(light.direction);
  const bool periodic = period > 0.0f;
  if (periodic && l.z <= 0.02f) {  // at or below the horizon: nothing is lit
    fill_transmittance(np, point_t, ground_t, ground_res, stride, 0.0f);
    return;
  }
  if (!opt.self_shadowing) {
    fill_transmittance(np, point_t, ground_t, ground_res, stride, 1.0f);
    return;
  }
  float maxr = 0.0f;
  for (float r : f.rad) maxr = std::max(maxr, r);
  const ShadowGrid g = make_shadow_grid(f, period, l, opt, ground_res, maxr);
  const std::vector<float> dens = optical_depth_grid(f, g, opt);
  for (size_t i = 0; i < np; ++i) point_t[i * stride] = std::exp(-point_optical_depth(g, dens, f.pos[i]));
  if (periodic) {
    const int R = g.res;
    const float* last = dens.data() + size_t(g.layers - 1) * R * R;
    for (int i = 0; i < R * R; ++i) ground_t[size_t(i) * stride] = std::exp(-last[i]);
  }
}

// ---- rasterisation ----

struct Projector {
  bool tile = false;
  int W = 0, H = 0;
  Vec3 v, right, up, center;
  float ps = 1.0f, period = 0.0f;

  Vec2 project(const Vec3& p) const {
    if (tile) {
      return {(p.x - p.z * v.x / v.z) / period * float(W),
              float(H) - (p.y - p.z * v.y / v.z) / period * float(H)};
    }
    const Vec3 d = p - center;
    return {glm::dot(d, right) / ps + 0.5f * float(W), 0.5f * float(H) - glm::dot(d, up) / ps};
  }
  // Larger is nearer the eye. In tile framing every pixel is a ray through a base point, and
  // points on one ray are ordered by height.
  float depth(const Vec3& p) const { return tile ? p.z : glm::dot(p, v); }
  // Pixels per world unit of fibre radius for a segment along `a`.
  float width_scale(const Vec3& a) const {
    if (!tile) return 1.0f / ps;
    // The fibre's shadow along v on the base plane: half-width r |v × a| / |(v × a).xy|.
    const Vec3 m = glm::cross(v, a);
    const float ml = glm::length(m), mxy = std::sqrt(m.x * m.x + m.y * m.y);
    const float k = mxy > 1e-6f ? std::min(ml / mxy, 1.0f / v.z) : 1.0f / std::sqrt(v.z);
    return k * float(W) / period;
  }
};

struct Frag {
  uint32_t pixel;
  float depth;
  float cov;
  uint32_t seg;
  float s;
  int16_t kx, ky;  // which periodic copy (tile framing)
};

struct Record {
  float w;
  uint32_t seg;  // UINT32_MAX: the ground
  float s;
};

Projector make_projector(const StrandPatch& patch, const StrandCamera& cam, int ss) {
  Projector pr;
  pr.tile = cam.framing == StrandCamera::Framing::Tile;
  pr.W = cam.width * ss, pr.H = cam.height * ss;
  pr.v = glm::normalize(cam.view);
  if (pr.tile) {
    PELT_CHECK(patch.period > 0.0f) << "tile framing needs a periodic patch";
    PELT_CHECK(cam.width == cam.height) << "tile framing needs square images";
    PELT_CHECK(pr.v.z > 0.02f) << "tile framing needs a view from above the base plane, view.z = " << pr.v.z;
    pr.period = patch.period;
  } else {
    PELT_CHECK(cam.extent > 0.0f);
    const Vec3 u = cam.up - glm::dot(cam.up, pr.v) * pr.v;
    PELT_CHECK(glm::length(u) > 1e-6f) << "camera up is parallel to the view";
    pr.up = glm::normalize(u);
    pr.right = glm::cross(pr.up, pr.v);
    pr.center = cam.center;
    pr.ps = cam.extent / float(pr.H);
  }
  return pr;
}

// The fragments of every pixel: fragments[start[p] .. start[p + 1]) cover pixel p.
struct Fragments {
  std::vector<uint32_t> start;
  std::vector<Frag> frags;
};

// The fragments one segment makes (its analytic coverage of each pixel it touches), appended.
void rasterise_segment(const Flat& f, const Projector& pr, const std::vector<Vec2>& xy,
                       const std::vector<float>& dep, size_t k, std::vector<Frag>& out) {
  const int W = pr.W, H = pr.H;
  const uint32_t i0 = f.seg[k];
  const Vec2 a = xy[i0], d = xy[i0 + 1] - a;
  const float scale = pr.width_scale(normalize_or(f.pos[i0 + 1] - f.pos[i0], pr.v));
  const float h0 = f.rad[i0] * scale, h1 = f.rad[i0 + 1] * scale;
  const float hm = std::max(h0, h1) + 1.0f;
  int x0 = int(std::floor(std::min(a.x, a.x + d.x) - hm)),
      x1 = int(std::floor(std::max(a.x, a.x + d.x) + hm));
  int y0 = int(std::floor(std::min(a.y, a.y + d.y) - hm)),
      y1 = int(std::floor(std::max(a.y, a.y + d.y) + hm));
  if (!pr.tile) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, W - 1), y1 = std::min(y1, H - 1);
  } else {
    x1 = std::min(x1, x0 + W - 1), y1 = std::min(y1, y0 + H - 1);  // a segment longer than the tile: clip
  }
  const float len2 = glm::dot(d, d);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const Vec2 c(float(ix) + 0.5f, float(iy) + 0.5f);
      const float s = len2 > 0.0f ? std::clamp(glm::dot(c - a, d) / len2, 0.0f, 1.0f) : 0.0f;
      const float dist = glm::length(c - (a + s * d));
      const float hw = h0 + s * (h1 - h0);
      const float cov = std::min(dist + hw, 0.5f) - std::max(dist - hw, -0.5f);
      if (!(cov > 1.0f / 512.0f)) continue;
      int px = ix, py = iy;
      int16_t kx = 0, ky = 0;
      if (pr.tile) {
        const int qx = int(std::floor(float(ix) / float(W))), qy = int(std::floor(float(iy) / float(H)));
        px = ix - qx * W, py = iy - qy * H;
        kx = int16_t(qx), ky = int16_t(qy);
      }
      out.push_back({uint32_t(size_t(py) * W + px), dep[i0] + s * (dep[i0 + 1] - dep[i0]),
                     std::min(cov, 1.0f), uint32_t(k), s, kx, ky});
    }
  }
}

// All fragments, segment chunk by chunk (deterministic order), counting-sorted by pixel.
Fragments rasterise(const Flat& f, const Projector& pr) {
  const size_t npix = size_t(pr.W) * size_t(pr.H);
  std::vector<Vec2> xy(f.pos.size());
  std::vector<float> dep(f.pos.size());
  for (size_t i = 0; i < f.pos.size(); ++i) xy[i] = pr.project(f.pos[i]), dep[i] = pr.depth(f.pos[i]);
  const size_t grain = 512;
  const size_t nchunks = (f.seg.size() + grain - 1) / grain;
  std::vector<std::vector<Frag>> chunks(nchunks);
  parallel_for(f.seg.size(), grain, [&](size_t b, size_t e) {
    std::vector<Frag>& out = chunks[b / grain];
    for (size_t k = b; k < e; ++k) rasterise_segment(f, pr, xy, dep, k, out);
  });
  size_t total = 0;
  for (const auto& c : chunks) total += c.size();
  check_allocation(checked_mul(total, 2 * sizeof(Frag)), "strand fragments");
  Fragments fr;
  fr.start.assign(npix + 1, 0);
  for (const auto& c : chunks)
    for (const Frag& q : c) ++fr.start[q.pixel + 1];
  for (size_t i = 0; i < npix; ++i) fr.start[i + 1] += fr.start[i];
  fr.frags.resize(total);
  std::vector<uint32_t> fill(fr.start.begin(), fr.start.end() - 1);
  for (auto& c : chunks) {
    for (const Frag& q : c) fr.frags[fill[q.pixel]++] = q;
    std::vector<Frag>().swap(c);
  }
  return fr;
}

// Merges the fragments of one fibre (adjacent segments of one strand copy), keeping the largest
// coverage, so a fibre's joints are not counted twice.
void merge_fibre_fragments(const Flat& f, std::vector<Frag>& tmp) {
  std::sort(tmp.begin(), tmp.end(), [&](const Frag& a, const Frag& b) {
    const uint32_t sa = f.seg_strand[a.seg], sb = f.seg_strand[b.seg];
    if (sa != sb) return sa < sb;
    if (a.kx != b.kx) return a.kx < b.kx;
    if (a.ky != b.ky) return a.ky < b.ky;
    return a.seg < b.seg;
  });
  size_t m = 0;
  uint32_t run_end = 0;  // the last segment of the current run
  for (size_t i = 0; i < tmp.size(); ++i) {
    const Frag cur = tmp[i];
    if (m > 0) {
      Frag& last = tmp[m - 1];
      if (f.seg_strand[last.seg] == f.seg_strand[cur.seg] && last.kx == cur.kx && last.ky == cur.ky &&
          cur.seg <= run_end + 1) {
        if (cur.cov > last.cov) last = cur;
        run_end = cur.seg;
        continue;
      }
    }
    tmp[m++] = cur;
    run_end = cur.seg;
  }
  tmp.resize(m);
}

// Front-to-back compositing of a pixel's merged fragments: the visible weight of each (and of
// the ground behind them); returns the pixel's alpha.
float composite(std::vector<Frag>& tmp, bool ground, std::vector<Record>& rec) {
  std::sort(tmp.begin(), tmp.end(), [](const Frag& a, const Frag& b) {
    return a.depth != b.depth ? a.depth > b.depth : a.seg < b.seg;
  });
  rec.clear();
  float trans = 1.0f;
  for (const Frag& fr : tmp) {
    rec.push_back({fr.cov * trans, fr.seg, fr.s});
    trans *= 1.0f - fr.cov;
    if (trans < 1e-4f) break;
  }
  if (ground && trans > 0.0f) {
    rec.push_back({trans, UINT32_MAX, 0.0f});
    trans = 0.0f;
  }
  return 1.0f - trans;
}

// The fibres of a periodic patch as a layer towards the light from direction l (layer_scattering
// in strands.h): τ = their projected area along l times `fiber_opacity` over the period's area
// across the beam, were they spread evenly (clumped fibres stop less: 1 − exp(−τ) is an upper
// bound of the shadow maps' mean), and the cylinders' and the R lobe's asymmetries weighted by that
// area.
LayerScattering layer_of(const Flat& f, float period, const Vec3& l, float fiber_opacity,
                         const FibreScattering& fs) {
  LayerScattering layer;
  if (!(l.z > 0.02f) || !(period > 0.0f)) return layer;
  double area = 0.0, sin_area = 0.0, spec_area = 0.0;
  for (const uint32_t i0 : f.seg) {
    const Vec3 d = f.pos[i0 + 1] - f.pos[i0];
    const float across = glm::length(glm::cross(d, l)), len = glm::length(d);
    const double a = double((f.rad[i0] + f.rad[i0 + 1]) * across);
    area += a;
    if (len > 0.0f) sin_area += a * double(std::min(1.0f, across / len));
    if (len > 0.0f) spec_area += a * double(fs.specular_asymmetry(std::abs(glm::dot(d, l)) / len));
  }
  layer.specular_asymmetry = area > 0.0 ? float(spec_area / area) : 0.0f;
  layer.depth = float(double(fiber_opacity) * area / (double(period) * double(period) * double(l.z)));
  layer.diffuse_asymmetry = area > 0.0 ? FibreScattering::cylinder_asymmetry(float(sin_area / area)) : 0.0f;
  return layer;
}

// ---- FibreModel::Chiang: the fibres as scatterers ----
//
// Multiple scattering for the Chiang fibre (issue 20 point 4), by the similarity relation
// (van de Hulst), with the fibre's own albedo ω and asymmetry g (chiang_fibre.h; forwards, g > 0:
// the fur's fibre lit across has ω = 0.97 / 0.91 in red / blue and g = 0.68, so a fibre stops
// 1 − ω g ≈ 0.34–0.38 of the light it intercepts and ω' ≈ 0.91 / 0.76), in two parts:
//  - Forward scattering through the patch (dual scattering's "global" part, Zinke et al. 2008,
//    reduced to its transmittance): the light a fibre sends on (its forward share ω g, mostly TT)
//    is counted as not stopped, so a point behind n fibres gets exp(−n (1 − ω g)) per channel
//    instead of exp(−n). n is read from the opacity shadow map as its optical depth over
//    `fiber_opacity` (the map deposits opacity × area; a Chiang fibre stops all the light on its
//    width and the lobes say where it goes), and ω g is the layer's mean towards that light
//    (chiang_layer). Zinke's spread of the forward lobe over many fibres is left out: the
//    transmittance is taken along the light's own direction, and the point scatters it by its own
//    S̄. The base behind the fibres gets the same coloured transmittance.
//  - The rest of the light scattered two or more times (dual scattering's "local" back-scattering
//    and the diffuse part): the similarity relation's isotropic layer of albedo
//    ω' = ω (1 − g) / (1 − ω g) and optical depth n (1 − ω g), Chandrasekhar–Hapke's
//    FibreScattering::multiple (the same term as FibreModel::Lambert's, here with g > 0, so
//    ω' < ω), added to every fibre of a periodic patch (Tile framing), unshadowed. Its single
//    scattering is the first part's; a lone tuft gets the first part only.
// Toward the eye the fibres stay opaque (compositing by coverage): the light that reaches the eye
// through a fibre in front (its TT towards the eye) is left to the second part.

using AbsorptionRgb = std::array<ChiangFibre::AbsorptionIndex, 3>;

// Each strand's absorption per channel, from its albedo read as Principled Hair's "Color".
std::vector<AbsorptionRgb> strand_absorption(const Flat& f, float radial_roughness) {
  std::vector<AbsorptionRgb> out(f.albedo.size());
  for (size_t i = 0; i < f.albedo.size(); ++i)
    for (int c = 0; c < 3; ++c)
      out[i][size_t(c)] =
          ChiangFibre::absorption_index(ChiangFibre::absorption_from_color(f.albedo[i][c], radial_roughness));
  return out;
}

// The fibres towards the light from l (unit) as a layer: ω and ω g per channel, each weighted by
// the light a segment intercepts (its projected area across l), and the number of fibres crossed
// down to the base (their projected area over the period's area across the beam).
void chiang_layer(const Flat& f, const std::vector<AbsorptionRgb>& absorb, const ChiangFibre& fibre,
                  float period, const Vec3& l, Vec3& albedo, Vec3& forward, float& crossings) {
  double area = 0.0, w_alb[3] = {0, 0, 0}, w_fwd[3] = {0, 0, 0};
  for (size_t k = 0; k < f.seg.size(); ++k) {
    const uint32_t i0 = f.seg[k];
    const Vec3 d = f.pos[i0 + 1] - f.pos[i0];
    const float len = glm::length(d);
    if (!(len > 0.0f)) continue;
    const double a = double((f.rad[i0] + f.rad[i0 + 1]) * glm::length(glm::cross(d, l)));
    const float sin_ti = std::min(1.0f, std::abs(glm::dot(d, l)) / len);
    const AbsorptionRgb& idx = absorb[f.seg_strand[k]];
    area += a;
    for (int c = 0; c < 3; ++c) {
      const double w = double(fibre.albedo(sin_ti, idx[size_t(c)]));
      w_alb[c] += a * w, w_fwd[c] += a * w * double(fibre.asymmetry(sin_ti, idx[size_t(c)]));
    }
  }
  for (int c = 0; c < 3; ++c) {
    albedo[c] = area > 0.0 ? float(w_alb[c] / area) : 0.0f;
    forward[c] = area > 0.0 ? std::max(0.0f, float(w_fwd[c] / area)) : 0.0f;
  }
  crossings =
      period > 0.0f && l.z > 0.02f ? float(area / (double(period) * double(period) * double(l.z))) : 0.0f;
}

// Shading of the composited records of a pixel, per light, into premultiplied colour.
struct Shader {
  const Flat& f;
  const StrandLighting& lighting;
  const StrandRenderOptions& opt;
  StrandShading sh;
  bool sum_lights = true;
  int W = 0, H = 0;
  Vec3 V;                        // towards the eye
  std::vector<Vec3> Ld, Hv, Lc;  // per light: direction, half vector, colour
  // FibreModel::Lambert: the fibre scattering, and the multiple scattering of each strand under
  // each light ([strand * lights + light]).
  FibreScattering fs;
  std::vector<Vec3> multiple;
  // FibreModel::Chiang: the fibre, each strand's absorption, and per light the exponent that turns
  // the shadow map's transmittance into the forward-scattered one and the multiple scattering.
  const ChiangFibre* chiang = nullptr;
  std::vector<AbsorptionRgb> absorb;
  std::vector<Vec3> extinction, chiang_multiple;

  Shader(const Flat& flat, const StrandLighting& lit, const StrandRenderOptions& o, const StrandShading& s,
         const Projector& pr, bool sum)
      : f(flat),
        lighting(lit),
        opt(o),
        sh(s),
        sum_lights(sum),
        W(pr.W),
        H(pr.H),
        V(pr.v),
        fs(o.fibre == FibreModel::Lambert ? s.shininess : 0.0f) {
    const size_t NL = lighting.lights.size();
    Ld.resize(NL), Hv.resize(NL), Lc.resize(NL);
    for (size_t l = 0; l < NL; ++l) {
      Ld[l] = glm::normalize(lighting.lights[l].direction);
      Hv[l] = normalize_or(Ld[l] + pr.v, pr.v);
      Lc[l] = lighting.lights[l].color;
    }
    if (opt.fibre == FibreModel::Lambert) prepare_lambert(pr);
    if (opt.fibre == FibreModel::Chiang) prepare_chiang(pr);
  }
  // The Chiang fibre's per-light terms from the lighting's layers (see "FibreModel::Chiang" above).
  void prepare_chiang(const Projector& pr) {
    const size_t NL = Ld.size();
    PELT_CHECK(lighting.layer_albedo.size() == NL && lighting.layer_forward.size() == NL &&
               lighting.layer_crossings.size() == NL)
        << "lighting computed for another fibre model";
    chiang = &ChiangFibre::shared(sh.roughness, sh.roughness, sh.ior);
    absorb = strand_absorption(f, sh.roughness);
    extinction.resize(NL), chiang_multiple.assign(NL, Vec3(0.0f));
    const float crossing_depth = std::max(opt.fiber_opacity, 1e-3f);  // the map's depth per fibre crossed
    for (size_t l = 0; l < NL; ++l) {
      for (int c = 0; c < 3; ++c) {
        const float w = std::clamp(lighting.layer_albedo[l][c], 0.0f, 1.0f);
        const float wg = std::clamp(lighting.layer_forward[l][c], 0.0f, w);
        extinction[l][c] = std::max(1e-3f, 1.0f - wg) / crossing_depth;
        if (pr.tile && w > 0.0f)
          chiang_multiple[l][c] =
              FibreScattering::multiple(w, wg / w, Ld[l].z, V.z, lighting.layer_crossings[l]);
      }
    }
  }
  // The shadow map's transmittance t towards light l as the forward-scattered one (Chiang fibre).
  Vec3 forward_transmittance(float t, size_t l) const {
    if (!(t > 0.0f)) return Vec3(0.0f);
    if (t >= 1.0f) return Vec3(1.0f);
    const float lt = std::log(t);
    return Vec3(std::exp(lt * extinction[l].x), std::exp(lt * extinction[l].y),
                std::exp(lt * extinction[l].z));
  }
  // In Tile framing, the multiple scattering of each strand's fibres (albedo and asymmetry) in the
  // layer towards each light, the fibres spread evenly over the period (layer_of).
  void prepare_lambert(const Projector& pr) {
    const size_t NL = Ld.size(), NS = f.albedo.size();
    multiple.assign(NS * NL, Vec3(0.0f));
    if (!pr.tile) return;
    for (size_t l = 0; l < NL; ++l) {
      const LayerScattering layer = layer_of(f, pr.period, Ld[l], opt.fiber_opacity, fs);
      for (size_t i = 0; i < NS; ++i)
        for (int c = 0; c < 3; ++c) {
          const float a = f.albedo[i][c];
          const float g =
              FibreScattering::fibre_asymmetry(a, layer.diffuse_asymmetry, layer.specular_asymmetry);
          multiple[i * NL + l][c] =
              FibreScattering::multiple(FibreScattering::fibre_albedo(a), g, Ld[l].z, V.z, layer.depth);
        }
    }
  }
  void add(float* acc, size_t l, float w, const Vec3& rad) const {
    float* a = acc + (sum_lights ? 0 : l * 3);
    a[0] += w * rad.x, a[1] += w * rad.y, a[2] += w * rad.z;
  }
  // The base plane at pixel (x, y): Lambertian, shadowed by the column of fibres above it.
  void ground(size_t x, size_t y, float w, float* acc) const {
    const int GR = lighting.ground_resolution;
    const size_t NL = Ld.size();
    const float gx = (float(x) + 0.5f) / float(W) * float(GR) - 0.5f;
    const float gy = (1.0f - (float(y) + 0.5f) / float(H)) * float(GR) - 0.5f;
    const float fx = std::floor(gx), fy = std::floor(gy), tx = gx - fx, ty = gy - fy;
    auto wrap = [&](int i) { return ((i % GR) + GR) % GR; };
    const size_t c00 = size_t(wrap(int(fy)) * GR + wrap(int(fx))),
                 c10 = size_t(wrap(int(fy)) * GR + wrap(int(fx) + 1));
    const size_t c01 = size_t(wrap(int(fy) + 1) * GR + wrap(int(fx))),
                 c11 = size_t(wrap(int(fy) + 1) * GR + wrap(int(fx) + 1));
    const float* G = lighting.ground_transmittance.data();
    for (size_t l = 0; l < NL; ++l) {
      const float tr = (G[c00 * NL + l] * (1 - tx) + G[c10 * NL + l] * tx) * (1 - ty) +
                       (G[c01 * NL + l] * (1 - tx) + G[c11 * NL + l] * tx) * ty;
      const Vec3 trc = chiang ? forward_transmittance(tr, l) : Vec3(tr);
      add(acc, l, w, Lc[l] * opt.ground_albedo * (std::max(0.0f, Ld[l].z) * trc + opt.ambient));
    }
  }
  // A fibre fragment, FibreModel::Lambert: single scattering shadowed and weighted by the fibre's
  // opacity, multiple scattering not shadowed.
  void fibre_lambert(const Record& r, float* acc) const {
    const size_t NL = Ld.size();
    const uint32_t v0 = f.seg[r.seg], v1 = v0 + 1, si = f.seg_strand[r.seg];
    const Vec3 T = normalize_or(f.tan[v0] + r.s * (f.tan[v1] - f.tan[v0]), f.tan[v0]);
    const Vec3 a = f.albedo[si];
    const float* t0 = lighting.point_transmittance.data() + size_t(v0) * NL;
    const float* t1 = lighting.point_transmittance.data() + size_t(v1) * NL;
    for (size_t l = 0; l < NL; ++l) {
      const float diffuse =
          (1.0f - FibreScattering::kFresnel) * FibreScattering::lambert_cylinder(T, Ld[l], V);
      const float spec = fs.specular(T, Ld[l], V);
      const float tr = (t0[l] + r.s * (t1[l] - t0[l])) * opt.fiber_opacity;
      add(acc, l, r.w,
          Lc[l] * (tr * (a * diffuse + Vec3(spec)) + multiple[size_t(si) * NL + l] + a * opt.ambient));
    }
  }
  // A fibre fragment, FibreModel::Chiang: π S̄ (the width average, chiang_fibre.h) under the
  // forward-scattered transmittance, plus the multiple scattering.
  void fibre_chiang(const Record& r, float* acc) const {
    const size_t NL = Ld.size();
    const uint32_t v0 = f.seg[r.seg], v1 = v0 + 1, si = f.seg_strand[r.seg];
    const Vec3 T = normalize_or(f.tan[v0] + r.s * (f.tan[v1] - f.tan[v0]), f.tan[v0]);
    const Vec3 a = f.albedo[si];
    const ChiangFibre::AbsorptionIndex* idx = absorb[si].data();
    const float* t0 = lighting.point_transmittance.data() + size_t(v0) * NL;
    const float* t1 = lighting.point_transmittance.data() + size_t(v1) * NL;
    for (size_t l = 0; l < NL; ++l) {
      const Vec3 tr = forward_transmittance(t0[l] + r.s * (t1[l] - t0[l]), l);
      const Vec3 single =
          tr.x + tr.y + tr.z > 0.0f ? kPi * chiang->width_averaged(T, Ld[l], V, idx) : Vec3(0.0f);
      add(acc, l, r.w, Lc[l] * (single * tr + chiang_multiple[l] + a * opt.ambient));
    }
  }
  // A fibre fragment, FibreModel::KajiyaKay.
  void fibre(const Record& r, float* acc) const {
    if (opt.fibre == FibreModel::Lambert) {
      fibre_lambert(r, acc);
      return;
    }
    if (opt.fibre == FibreModel::Chiang) {
      fibre_chiang(r, acc);
      return;
    }
    const size_t NL = Ld.size();
    const uint32_t v0 = f.seg[r.seg], v1 = v0 + 1;
    const Vec3 T = normalize_or(f.tan[v0] + r.s * (f.tan[v1] - f.tan[v0]), f.tan[v0]);
    const Vec3 alb = f.albedo[f.seg_strand[r.seg]];
    const float* t0 = lighting.point_transmittance.data() + size_t(v0) * NL;
    const float* t1 = lighting.point_transmittance.data() + size_t(v1) * NL;
    for (size_t l = 0; l < NL; ++l) {
      const float TL = glm::dot(T, Ld[l]);
      const float sin_tl = std::sqrt(std::max(0.0f, 1.0f - TL * TL));
      const float TH = glm::dot(T, Hv[l]);
      const float spec =
          sh.specular > 0.0f ? std::pow(std::max(0.0f, 1.0f - TH * TH), 0.5f * sh.shininess) : 0.0f;
      const float tr = t0[l] + r.s * (t1[l] - t0[l]);
      add(acc, l, r.w,
          Lc[l] * (tr * (alb * (sh.diffuse * sin_tl) + Vec3(sh.specular * spec)) + alb * opt.ambient));
    }
  }
};

// Box-filters the subpixels of each output image and divides by alpha.
std::vector<StrandImage> downsample(const std::vector<float>& color, const std::vector<float>& alpha,
                                    const StrandCamera& cam, int ss, size_t nout) {
  std::vector<StrandImage> out(nout);
  const int w = cam.width, h = cam.height, W = cam.width * ss;
  const size_t npix = size_t(W) * size_t(cam.height * ss);
  const float inv = 1.0f / float(ss * ss);
  for (size_t o = 0; o < nout; ++o) {
    Image img(w, h, 4);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        float c[4] = {0, 0, 0, 0};
        for (int j = 0; j < ss; ++j) {
          for (int i = 0; i < ss; ++i) {
            const size_t p = size_t(y * ss + j) * W + size_t(x * ss + i);
            for (int k = 0; k < 3; ++k) c[k] += color[(o * npix + p) * 3 + k];
            c[3] += alpha[p];
          }
        }
        float* d = img.pixel(x, y);
        const float a = c[3] * inv;
        for (int k = 0; k < 3; ++k) d[k] = a > 1e-6f ? c[k] * inv / a : 0.0f;
        d[3] = a;
      }
    }
    out[o].rgba = std::move(img);
  }
  return out;
}

std::vector<StrandImage> render_impl(const StrandPatch& patch, const StrandCamera& cam,
                                     const StrandLighting& lighting, const StrandRenderOptions& opt,
                                     bool sum_lights) {
  const Flat f = flatten(patch);
  PELT_CHECK(lighting.point_transmittance.size() == f.pos.size() * lighting.lights.size())
      << "lighting computed for another patch";
  PELT_CHECK(cam.width > 0 && cam.height > 0 && cam.width <= 16384 && cam.height <= 16384)
      << cam.width << "x" << cam.height;
  const int ss = std::clamp(opt.supersampling, 1, 16);
  const Projector pr = make_projector(patch, cam, ss);
  const size_t npix = size_t(pr.W) * size_t(pr.H);
  const size_t nout = sum_lights ? 1 : lighting.lights.size();
  check_allocation(checked_mul(checked_mul(npix, nout + 1), 4 * sizeof(float)), "strand images");
  const Fragments fr = rasterise(f, pr);
  const Shader shader(f, lighting, opt, patch.shading, pr, sum_lights);
  const bool ground = pr.tile && opt.ground;

  // Premultiplied colour per output image, and alpha.
  std::vector<float> color(npix * nout * 3, 0.0f), alpha(npix, 0.0f);
  parallel_for(size_t(pr.H), 4, [&](size_t yb, size_t ye) {
    std::vector<Frag> tmp;
    std::vector<Record> rec;
    std::vector<float> acc(nout * 3);
    for (size_t y = yb; y < ye; ++y) {
      for (size_t x = 0; x < size_t(pr.W); ++x) {
        const size_t p = y * pr.W + x;
        tmp.assign(fr.frags.begin() + fr.start[p], fr.frags.begin() + fr.start[p + 1]);
        merge_fibre_fragments(f, tmp);
        alpha[p] = composite(tmp, ground, rec);
        if (rec.empty()) continue;
        std::fill(acc.begin(), acc.end(), 0.0f);
        for (const Record& r : rec) {
          if (r.seg == UINT32_MAX)
            shader.ground(x, y, r.w, acc.data());
          else
            shader.fibre(r, acc.data());
        }
        for (size_t o = 0; o < nout; ++o)
          for (int c = 0; c < 3; ++c) color[(o * npix + p) * 3 + c] = acc[o * 3 + c];
      }
    }
  });
  return downsample(color, alpha, cam, ss, nout);
}

}  // namespace

StrandLighting light_strands(const StrandPatch& patch, const std::vector<StrandLight>& lights,
                             const StrandRenderOptions& options) {
  const Flat f = flatten(patch);
  StrandLighting L;
  L.lights = lights;
  L.period = patch.period;
  const size_t NL = lights.size(), np = f.pos.size();
  L.ground_resolution = patch.period > 0.0f ? std::max(4, options.shadow_resolution) : 0;
  const size_t ng = size_t(L.ground_resolution) * size_t(L.ground_resolution);
  check_allocation(checked_mul(checked_mul(np + ng, NL), sizeof(float)), "strand shadowing");
  L.point_transmittance.assign(np * NL, 1.0f);
  L.ground_transmittance.assign(ng * NL, 1.0f);
  parallel_for(NL, 1, [&](size_t b, size_t e) {
    for (size_t l = b; l < e; ++l) {
      shadow_light(f, patch.period, lights[l], options, L.point_transmittance.data() + l,
                   L.ground_transmittance.data() + l, L.ground_resolution, NL);
    }
  });
  if (options.fibre == FibreModel::Chiang) {
    const ChiangFibre& fibre =
        ChiangFibre::shared(patch.shading.roughness, patch.shading.roughness, patch.shading.ior);
    const std::vector<AbsorptionRgb> absorb = strand_absorption(f, patch.shading.roughness);
    L.layer_albedo.assign(NL, Vec3(0.0f)), L.layer_forward.assign(NL, Vec3(0.0f)),
        L.layer_crossings.assign(NL, 0.0f);
    parallel_for(NL, 1, [&](size_t b, size_t e) {
      for (size_t l = b; l < e; ++l)
        chiang_layer(f, absorb, fibre, patch.period, glm::normalize(lights[l].direction), L.layer_albedo[l],
                     L.layer_forward[l], L.layer_crossings[l]);
    });
  }
  return L;
}

LayerScattering layer_scattering(const StrandPatch& patch, const Vec3& direction, float fiber_opacity,
                                 const FibreScattering& fibre) {
  return layer_of(flatten(patch), patch.period, glm::normalize(direction), fiber_opacity, fibre);
}

StrandImage render_strands(const StrandPatch& patch, const StrandCamera& camera,
                           const std::vector<StrandLight>& lights, const StrandRenderOptions& options) {
  return std::move(render_impl(patch, camera, light_strands(patch, lights, options), options, true).front());
}

std::vector<StrandImage> render_strands_multi(const StrandPatch& patch, const StrandCamera& camera,
                                              const std::vector<StrandLight>& lights,
                                              const StrandRenderOptions& options) {
  return render_impl(patch, camera, light_strands(patch, lights, options), options, false);
}

std::vector<StrandImage> render_strands_multi(const StrandPatch& patch, const StrandCamera& camera,
                                              const StrandLighting& lighting,
                                              const StrandRenderOptions& options) {
  return render_impl(patch, camera, lighting, options, false);
}

}  // namespace pelt
