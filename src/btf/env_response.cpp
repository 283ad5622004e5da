#include <pelt/btf/env_response.h>

#include <pelt/core/error.h>
#include <pelt/core/parallel.h>

#include <algorithm>
#include <cmath>

namespace pelt {

LightFootprints light_footprints(const LowPassBtf& btf) {
  PELT_CHECK(!btf.empty()) << "an empty BTF";
  constexpr int kTheta = 256, kPhi = 512;
  const size_t nl = size_t(btf.light_count());
  // The light weights reach to the fade's end, below the horizon when set (fur is a volume).
  const double theta_max = double(radians(btf.light_fade_end_deg()));
  // Per θ ring, partial sums (the rings run in parallel, then add up in order: deterministic).
  std::vector<std::vector<double>> ring_omega(kTheta), ring_moment(kTheta);
  parallel_for(kTheta, 8, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r) {
      std::vector<double>& om = ring_omega[r];
      std::vector<double>& mo = ring_moment[r];
      om.assign(nl, 0.0), mo.assign(nl * 3, 0.0);
      const double theta = (double(r) + 0.5) / kTheta * theta_max;
      const double d_omega = std::sin(theta) * (theta_max / kTheta) * (2 * kPi / kPhi);
      for (int a = 0; a < kPhi; ++a) {
        const double phi = (a + 0.5) / kPhi * 2 * kPi;
        const Vec3 l(float(std::sin(theta) * std::cos(phi)), float(std::sin(theta) * std::sin(phi)),
                     float(std::cos(theta)));
        const DirWeights w = btf.light_weights(l);
        for (int i = 0; i < w.count; ++i) {
          const size_t k = w.index[i];
          const double x = double(w.weight[i]) * d_omega;
          om[k] += x;
          mo[k * 3] += x * l.x, mo[k * 3 + 1] += x * l.y, mo[k * 3 + 2] += x * l.z;
        }
      }
    }
  });
  std::vector<double> om(nl, 0.0), mo(nl * 3, 0.0);
  for (int r = 0; r < kTheta; ++r) {
    for (size_t k = 0; k < nl; ++k) om[k] += ring_omega[size_t(r)][k];
    for (size_t k = 0; k < nl * 3; ++k) mo[k] += ring_moment[size_t(r)][k];
  }
  LightFootprints f;
  f.solid_angle.resize(nl);
  f.moment.resize(nl);
  for (size_t k = 0; k < nl; ++k) {
    f.solid_angle[k] = float(om[k]);
    f.moment[k] = Vec3(float(mo[k * 3]), float(mo[k * 3 + 1]), float(mo[k * 3 + 2]));
  }
  return f;
}

BtfEnvResponse::BtfEnvResponse(const LowPassBtf& btf)
    : k_(btf.k()), views_(btf.view_count()), lights_(btf.light_count()) {
  const LightFootprints f = light_footprints(btf);
  double total = 0;
  for (float o : f.solid_angle) total += o;
  total_ = float(total);
  const size_t texels = size_t(k_) * size_t(k_), nv = size_t(views_), nl = size_t(lights_);
  data_.assign(texels * nv * 6, 0.0f);
  const float* src = btf.data().data();
  parallel_for(texels * nv, 64, [&](size_t b, size_t e) {
    for (size_t tv = b; tv < e; ++tv) {
      const float* row = src + tv * nl * 3;  // (texel, view) rows are consecutive in the BTF too
      DVec3 a(0), d(0);
      for (size_t l = 0; l < nl; ++l) {
        const float* p = row + l * 3;
        a += double(f.solid_angle[l]) * DVec3(p[0], p[1], p[2]);
        const double lum = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
        d += lum * DVec3(f.moment[l]);
      }
      float* o = &data_[tv * 6];
      o[0] = float(a.x), o[1] = float(a.y), o[2] = float(a.z);
      o[3] = float(d.x), o[4] = float(d.y), o[5] = float(d.z);
    }
  });
}

Vec3 BtfEnvResponse::mean_response() const {
  Vec3 sum(0);
  for (size_t i = 0; i + 5 < data_.size(); i += 6) sum += Vec3(data_[i], data_[i + 1], data_[i + 2]);
  return sum / float(std::max<size_t>(1, data_.size() / 6));
}

}  // namespace pelt
