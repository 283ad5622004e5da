#pragma once
// A low-pass-filtered BTF (§3, §4.5): the appearance of a tileable material patch as a function
// of texture position, view direction and light direction, blurred and downsampled over texture
// position to a K x K texel grid (K = 1: one colour per direction pair, a BRDF-like table that
// still carries the material's anisotropy and self-shadowing).
//
// Frame (docs/design.md, "Frames"): directions are in the local frame of a shading point, z = the surface
// normal, x = the tilt (strand) direction projected onto the tangent plane, y = z × x. A direction
// is (θ, φ): θ from the normal, φ from x towards y, both in degrees. Views point from the surface
// to the eye, lights from the surface to the light.
//
// Texel grid: texel (i, j) covers u in [i/K, (i+1)/K) and v in [j/K, (j+1)/K); i runs along u
// (= the tilt direction x), j along v (= y); j = 0 is the v = 0 edge (the bottom row of an image
// with v up). uv wraps: the patch tiles.
//
// Memory layout: one float array of linear RGB,
//     data[(((j * K + i) * V + view) * L + light) * 3 + channel]
// so the nine (view, light) pairs of one lookup and a texel's neighbours in light lie close
// together. Values are linear RGB radiance factors as measured (the images already include the
// light's cosine falloff); >= 0 and finite.
//
// Evaluation (the renderer's hot path, allocation-free): view_weights() and light_weights() give
// at most three (index, weight) pairs each — barycentric on a Delaunay triangulation of each
// hemisphere's samples, see hemisphere.h — and eval() sums at most 4 texels × 3 × 3 samples.
// Directions below the horizon: a view with z < 0 is clamped to the horizon (z = 0, same azimuth).
// Lights: sets may sample light directions below the horizon (θ up to kMaxLightThetaDeg: fur is a
// volume, and a virtual acquisition can light its strands from there); the deepest sampled light
// elevation is θmax. A set sampled no further than the horizon (a measured one) fades between
// θmax (at most 89°) and d = light_below_horizon_deg() below the horizon, a light below the
// horizon being looked up at the horizon (same azimuth); a set sampled below it is looked up
// where the light is (clamped to the samples' hull past θmax) and fades between θmax and the
// deeper of 90° + d and θmax + kMeasuredFadeDeg. The fade is s((cos θ − cos θend) /
// (cos θmax − cos θend)), s(t) = 3t² − 2t³: 1 at θmax, 0 at θend, C¹ on both ends, so a setting
// light darkens smoothly instead of switching off; past θend a light gives no light (empty
// weights, eval returns 0). d is 0 unless set; scenes set btf.below_horizon_deg (20).
#include <pelt/btf/hemisphere.h>
#include <pelt/core/math.h>

#include <string>
#include <vector>

namespace pelt {

// Where a lookup falls on the texel grid: at most 4 texels (bilinear, wrapping) with weights.
struct TexelWeights {
  int count = 0;
  uint32_t offset[4] = {0, 0, 0, 0};  // float offset of the texel's (view 0, light 0) red value
  uint32_t texel[4] = {0, 0, 0, 0};   // the texel's index, j · K + i (offset = texel · V · L · 3)
  float weight[4] = {0, 0, 0, 0};
};

class LowPassBtf {
 public:
  LowPassBtf() = default;
  // A BTF with the given sampling and a K x K grid, all values 0. Directions must be distinct,
  // with θ in [0°, 90°] (PELT_CHECK); throws MemoryLimitError when the table would not fit.
  LowPassBtf(std::vector<HemiDirection> views, std::vector<HemiDirection> lights, int k);

  int view_count() const { return int(views_.size()); }
  int light_count() const { return int(lights_.size()); }
  int k() const { return k_; }
  const std::vector<HemiDirection>& views() const { return views_; }
  const std::vector<HemiDirection>& lights() const { return lights_; }
  bool empty() const { return data_.empty(); }

  // The layout above: index of the red value of (texel i, j; view; light).
  size_t offset(int i, int j, int view, int light) const {
    return ((((size_t(j) * size_t(k_) + size_t(i)) * views_.size() + size_t(view)) * lights_.size()) +
            size_t(light)) *
           3;
  }
  Vec3 sample(int i, int j, int view, int light) const {
    const float* p = data_.data() + offset(i, j, view, light);
    return Vec3(p[0], p[1], p[2]);
  }
  void set_sample(int i, int j, int view, int light, const Vec3& rgb) {
    float* p = data_.data() + offset(i, j, view, light);
    p[0] = rgb.x, p[1] = rgb.y, p[2] = rgb.z;
  }
  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  // Weights over the view samples for `view_local` (non-zero; z < 0 clamps to the horizon).
  DirWeights view_weights(const Vec3& view_local) const;
  // Weights over the light samples (count 0 for z <= -sin(light_below_horizon_deg()); faded near
  // and below the horizon, see above).
  DirWeights light_weights(const Vec3& light_local) const;
  // Bilinear texel weights for `uv` (wrapping; any real uv).
  TexelWeights texel_weights(Vec2 uv) const;

  Vec3 eval(const TexelWeights& t, const DirWeights& view, const DirWeights& light) const {
    Vec3 sum(0.0f);
    const size_t lstride = 3, vstride = lights_.size() * 3;
    const float* base = data_.data();
    for (int a = 0; a < t.count; ++a) {
      for (int b = 0; b < view.count; ++b) {
        const float* row = base + t.offset[a] + view.index[b] * vstride;
        const float wv = t.weight[a] * view.weight[b];
        for (int c = 0; c < light.count; ++c) {
          const float* p = row + light.index[c] * lstride;
          const float w = wv * light.weight[c];
          sum.x += w * p[0], sum.y += w * p[1], sum.z += w * p[2];
        }
      }
    }
    return sum;
  }
  Vec3 eval(Vec2 uv, const DirWeights& view, const DirWeights& light) const {
    return eval(texel_weights(uv), view, light);
  }
  Vec3 eval(Vec2 uv, const Vec3& view_local, const Vec3& light_local) const {
    return eval(texel_weights(uv), view_weights(view_local), light_weights(light_local));
  }

  // Free text saying where the data came from (stored in the .pbtf).
  std::string description;

  // Light elevations are at most this (60° below the horizon); views at most 90°.
  static constexpr float kMaxLightThetaDeg = 150.0f;
  // How far past the deepest light sample of a set sampled below the horizon the fade runs.
  static constexpr float kMeasuredFadeDeg = 10.0f;

  // The deepest sampled light elevation θmax, where the fade starts (degrees; at most 89 for a
  // set sampled no further than the horizon).
  float light_fade_start_deg() const { return fade_start_deg_; }
  // Where the fade ends (degrees from the normal) and its cosine, for shaders that mirror
  // light_weights().
  float light_fade_end_deg() const { return fade_end_deg_; }
  float light_fade_end_cos() const { return end_cos_; }
  // Whether the set samples lights below the horizon.
  bool lights_below_horizon() const { return below_sampled_; }

  // How far below a point's horizon a light still reaches the fur (degrees; 0: the fade ends
  // at the horizon, as measured sets have it). Fur is a volume: a light a little below the
  // horizon of the skin still lights the upper parts of the strands (over a body of radius R
  // with fur of height h, up to acos(R / (R + h)), 20-25 degrees for the bundled meshes), so the
  // fade from the top sample runs on to this depth, with the light looked up at the horizon
  // (its azimuth kept) once it is below it. Without it every surface past the terminator is
  // black at once, and so is every silhouette pixel whose normal turns away from the light.
  // A set whose light samples reach below the horizon fades past them as above.
  void set_light_below_horizon_deg(float deg);
  float light_below_horizon_deg() const { return below_deg_; }

 private:
  std::vector<HemiDirection> views_, lights_;
  int k_ = 0;
  std::vector<float> data_;
  HemisphereInterpolator view_interp_, light_interp_;
  void update_fade();
  float fade_start_deg_ = 89.0f, fade_cos_ = 0.0f;
  float fade_end_deg_ = 90.0f, end_cos_ = 0.0f;
  float below_deg_ = 0.0f;
  bool below_sampled_ = false;
};

// The Bonn UBO2003 sampling: θ = 0, 15, 30, 45, 60, 75° with 1, 6, 12, 18, 20, 24 azimuths evenly
// from φ = 0 — 81 directions (docs/design.md, "The BTF"). Used by synthesis; imports read theirs from file
// names.
std::vector<HemiDirection> ubo2003_directions();

}  // namespace pelt
