#pragma once
// A BTF's response to light from every direction (docs/btf.md, "Environment light"): what the BTF
// shader needs to light a point with an environment without integrating over the light
// hemisphere per pixel.
//
// The BTF is interpolated over light direction with weights w_l(ω) (LowPassBtf::light_weights:
// barycentric on the light samples' triangulation, faded past the deepest sample to
// light_fade_end_deg(), zero further down), so
// under radiance L(ω) from every direction a texel t seen from view sample v sends
//     ∫ Σ_l BTF(t, v, l) w_l(ω) L(ω) dω = Σ_l BTF(t, v, l) ∫ w_l(ω) L(ω) dω.
// Per light sample the footprint's solid angle Ω_l = ∫ w_l dω and its first moment
// c_l = ∫ w_l ω dω are integrated once (light_footprints, a midpoint rule on a 256 x 512 (θ, φ)
// grid). Then, per (texel, view sample),
//     A(t, v) = Σ_l BTF(t, v, l) Ω_l                   (RGB: the response to a unit environment)
//     D(t, v) = Σ_l lum(BTF(t, v, l)) c_l              (local frame: the response-weighted mean
//                                                       light direction, a "bent normal", unnormalised)
// with lum the Rec. 709 luminance. A constant environment of radiance L gives exactly A · L. A
// smooth one is read as A · E(D / |D|), E the environment's cosine-filtered radiance
// (render/environment.h): the BTF's response to light is a broad lobe around D (measured values
// carry the light's cosine), so averaging L over a cosine lobe about D stands in for averaging it
// over the response itself. The same view and texel weights that interpolate the BTF
// interpolate A and D (eval), so one environment lookup per shaded point suffices.
//
// Normalisation: Σ_l Ω_l = ∫ Σ_l w_l dω = 2π (1 − cos θmax / 2) — the whole hemisphere less what
// the horizon fade between the highest light sample θmax and the horizon takes (∫₀¹ s = 1/2 of
// that band's cos-measure) — so a BTF constant c over its light samples has A = c · 2π (1 − cos θmax / 2).
// With light below the horizon (btf.below_horizon_deg, or a set sampled below it) the integral
// runs on to the fade's end and the total grows by what the weights cover below the horizon.

#include <pelt/btf/btf.h>

#include <vector>

namespace pelt {

struct LightFootprints {
  std::vector<float> solid_angle;  // Ω_l, steradians
  std::vector<Vec3> moment;        // c_l, local frame
};
LightFootprints light_footprints(const LowPassBtf& btf);

class BtfEnvResponse {
 public:
  BtfEnvResponse() = default;
  explicit BtfEnvResponse(const LowPassBtf& btf);

  // A and D interpolated with the BTF's own texel and view weights.
  void eval(const TexelWeights& t, const DirWeights& view, Vec3& a, Vec3& d) const {
    a = Vec3(0), d = Vec3(0);
    for (int i = 0; i < t.count; ++i) {
      // Here a texel holds V · 6 floats (its index, not the BTF's offset: no division by L).
      const float* base = data_.data() + size_t(t.texel[i]) * size_t(views_) * 6;
      for (int b = 0; b < view.count; ++b) {
        const float* p = base + size_t(view.index[b]) * 6;
        const float w = t.weight[i] * view.weight[b];
        a += w * Vec3(p[0], p[1], p[2]);
        d += w * Vec3(p[3], p[4], p[5]);
      }
    }
  }
  // Layout: data[((j · K + i) · V + view) · 6 + 0..2] = A (RGB), + 3..5 = D (x, y, z).
  const std::vector<float>& data() const { return data_; }
  int k() const { return k_; }
  int view_count() const { return views_; }
  // Σ_l Ω_l (see above).
  float total_solid_angle() const { return total_; }
  // A averaged over every texel and view sample (RGB).
  Vec3 mean_response() const;

 private:
  std::vector<float> data_;
  int k_ = 0, views_ = 0, lights_ = 1;
  float total_ = 0;
};

}  // namespace pelt
