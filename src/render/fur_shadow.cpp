#include <pelt/render/fur_shadow.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pelt {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// τ(d) of one texel from its layers' amounts a (t.yzw) and mean depths past z0 (m.xyz): layer k's
// amount arrives spread evenly over m_k ± h_k, h_k the distance from m_k to the nearer of the
// layer's ends (all of the layer when its fur is even through it, as Yuksel & Keyser interpolate;
// a narrow band when its fur is bunched at one end). 0 in front of z0, and where there is no fur.
float texel_depth(const Vec4& t, const Vec4& m, const float start[3], const float end[3], float min_half,
                  float d) {
  const float r = d - t.x;
  if (!(r > 0)) return 0.0f;  // in front of the first fur, or no fur (+inf)
  float tau = 0;
  for (int k = 0; k < 3; ++k) {
    const float a = t[k + 1];
    if (!(a > 0)) continue;
    const float h = std::max(std::min(m[k] - start[k], end[k] - m[k]), min_half);
    tau += a * std::clamp((r - m[k] + h) / (2.0f * h), 0.0f, 1.0f);
  }
  return tau;
}

// One sample of a strand as the map sees it: map position (texels, less half a texel), depth
// along the light and optical area over the texel's area.
struct Splat {
  float x, y, depth, tau;
};

// The samples of every strand: kSamples along it, each a share of its area.
std::vector<Splat> make_splats(const Camera& cam, const Camera::PixelSize& unit_px,
                               const std::vector<FurStrand>& strands) {
  constexpr int kSamples = FurOpacityMap::kSamples;
  std::vector<Splat> splats;
  splats.reserve(strands.size() * kSamples);
  for (const FurStrand& s : strands) {
    if (!(s.area > 0)) continue;
    for (int k = 0; k < kSamples; ++k) {
      const Vec3 p = glm::mix(s.root, s.tip, (float(k) + 0.5f) / float(kSamples));
      const Vec4 clip = cam.to_clip(p);
      if (!(clip.w > 0)) continue;
      const Vec3 sc = cam.clip_to_screen(clip);
      const float depth = glm::dot(p - cam.eye, cam.forward);
      const float texel = unit_px.at(depth) / float(cam.width);
      if (!(texel > 0)) continue;
      splats.push_back({sc.x - 0.5f, sc.y - 0.5f, depth, s.area / float(kSamples) / (texel * texel)});
    }
  }
  return splats;
}

// Bilinear footprints: f(texel index, weight) for the four texels of a splat (those off the n x n
// map skipped).
template <class F>
void each_texel(const Splat& s, int n, F&& f) {
  const int x0 = int(std::floor(s.x)), y0 = int(std::floor(s.y));
  const float fx = s.x - float(x0), fy = s.y - float(y0);
  const float w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  for (int j = 0; j < 4; ++j) {
    const int x = x0 + (j & 1), y = y0 + (j >> 1);
    if (x < 0 || y < 0 || x >= n || y >= n || !(w[j] > 0)) continue;
    f(size_t(y) * size_t(n) + size_t(x), w[j]);
  }
}

// The first fur each texel sees; a texel that sees none takes its 3 x 3 neighbours' nearest (the
// smoothed opacity reaches it).
std::vector<float> first_fur(const std::vector<Splat>& splats, int n) {
  std::vector<float> first(size_t(n) * size_t(n), kInf), z0(first.size(), kInf);
  for (const Splat& s : splats)
    each_texel(s, n, [&](size_t i, float) { first[i] = std::min(first[i], s.depth); });
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      float m = first[size_t(y) * size_t(n) + size_t(x)];
      for (int dy = -1; dy <= 1 && !(m < kInf); ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < n && yy < n)
            m = std::min(m, first[size_t(yy) * size_t(n) + size_t(xx)]);
        }
      z0[size_t(y) * size_t(n) + size_t(x)] = m;
    }
  return z0;
}

// [1 2 1] along the rows and the columns of an n x n map (the edges clamp).
void smooth(std::vector<Vec3>& v, int n) {
  std::vector<Vec3> tmp(v.size());
  auto at = [&](const std::vector<Vec3>& a, int x, int y) {
    return a[size_t(std::clamp(y, 0, n - 1)) * size_t(n) + size_t(std::clamp(x, 0, n - 1))];
  };
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      tmp[size_t(y) * size_t(n) + size_t(x)] =
          0.25f * (at(v, x - 1, y) + 2.0f * at(v, x, y) + at(v, x + 1, y));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      v[size_t(y) * size_t(n) + size_t(x)] =
          0.25f * (at(tmp, x, y - 1) + 2.0f * at(tmp, x, y) + at(tmp, x, y + 1));
}

}  // namespace

std::vector<float> unit_view_coverage(const MaterialUnit& unit, const std::vector<float>& thresholds) {
  std::vector<float> out;
  for (const UnitView& v : unit.views) {
    const Image& img = v.image;
    const size_t n = size_t(img.width()) * size_t(img.height());
    double kept = 0;
    for (const float t : thresholds)
      for (size_t i = 0; i < n; ++i) kept += img.data()[i * 2 + 1] >= t ? 1.0 : 0.0;
    out.push_back(n > 0 && !thresholds.empty() ? float(kept / double(n * thresholds.size())) : 0.0f);
  }
  return out;
}

std::vector<FurStrand> fur_strands(const SurfacePoints& points, const MicropolygonParams& params,
                                   const ViewSelector& selector, const std::vector<float>& coverage,
                                   const Light& light) {
  std::vector<FurStrand> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3 p = points.position[i], n = points.normal[i], t = points.tilt[i];
    const float scale = points.scale.empty() ? 1.0f : points.scale[i];
    const float L = params.height * scale, W = params.width * scale;
    const Vec3 l =
        light.type == LightType::Directional ? light.direction : normalize_or(light.position - p, n);
    const ImageChoice choice = selector.select(n, t, l);
    float c = 0;
    for (int k = 0; k < choice.count; ++k)
      if (choice.image[k] < coverage.size()) c += choice.weight[k] * coverage[choice.image[k]];
    FurStrand& s = out[i];
    s.root = params.anchor == Anchor::Base ? p : p - 0.5f * L * t;
    s.tip = s.root + L * t;
    s.area = c * W * L;
  }
  return out;
}

int fur_map_size(float extent, float height) {
  if (!(height > 0) || !(extent > 0)) return FurOpacityMap::kMinSize;
  const float n = std::ceil(FurOpacityMap::kTexelsPerHeight * extent / height);
  return int(std::clamp(n, float(FurOpacityMap::kMinSize), float(FurOpacityMap::kMaxSize)));
}

FurOpacityMap::FurOpacityMap(const Camera& light_cam, float height, const std::vector<FurStrand>& strands)
    : cam_(light_cam), height_(height) {
  const Camera::PixelSize unit_px = [&] {
    Camera c = light_cam;
    c.width = c.height = 1;
    return c.pixel_size();
  }();
  const float target_depth = glm::dot(light_cam.target - light_cam.eye, light_cam.forward);
  size_ = fur_map_size(unit_px.at(target_depth), height);
  cam_.width = cam_.height = size_;
  texel_scale_ = cam_.orthographic() ? cam_.ortho_height / float(size_)
                                     : 2.0f * std::tan(0.5f * cam_.fov_y) / float(size_);
  const int n = size_;
  const std::vector<Splat> splats = make_splats(cam_, unit_px, strands);
  const std::vector<float> z0 = first_fur(splats, n);
  const float end[3] = {kLayerEnd[0] * height, kLayerEnd[1] * height, kLayerEnd[2] * height};
  // Each sample's optical area into the layer its depth falls in past the texel's z0, with its
  // depth (the layer's first moment); both smoothed.
  std::vector<Vec3> amount(z0.size(), Vec3(0)), moment(z0.size(), Vec3(0));
  for (const Splat& s : splats)
    each_texel(s, n, [&](size_t i, float w) {
      const float r = s.depth - z0[i];
      const int k = r < end[0] ? 0 : r < end[1] ? 1 : r < end[2] ? 2 : -1;
      if (k < 0) return;
      amount[i][k] += w * s.tau;
      moment[i][k] += w * s.tau * r;
    });
  smooth(amount, n);
  smooth(moment, n);
  texels_.resize(2 * z0.size());
  for (size_t i = 0; i < z0.size(); ++i) {
    Vec4 mean(0);
    for (int k = 0; k < 3; ++k) mean[k] = amount[i][k] > 0 ? moment[i][k] / amount[i][k] : 0.0f;
    texels_[2 * i] = Vec4(z0[i], amount[i]);
    texels_[2 * i + 1] = mean;
  }
}

float FurOpacityMap::optical_depth(const Vec2& s, float d) const {
  const float start[3] = {0.0f, kLayerEnd[0] * height_, kLayerEnd[1] * height_};
  const float end[3] = {kLayerEnd[0] * height_, kLayerEnd[1] * height_, kLayerEnd[2] * height_};
  const float min_half = kMinHalfWidth * height_;
  const float sx = s.x - 0.5f, sy = s.y - 0.5f;
  const int x0 = int(std::floor(sx)), y0 = int(std::floor(sy));
  const float fx = sx - float(x0), fy = sy - float(y0);
  const int n = size_;
  auto tau = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= n || y >= n) return 0.0f;
    const size_t i = 2 * (size_t(y) * size_t(n) + size_t(x));
    return texel_depth(texels_[i], texels_[i + 1], start, end, min_half, d);
  };
  return (1 - fy) * ((1 - fx) * tau(x0, y0) + fx * tau(x0 + 1, y0)) +
         fy * ((1 - fx) * tau(x0, y0 + 1) + fx * tau(x0 + 1, y0 + 1));
}

float FurOpacityMap::transmittance(const Vec3& q, const Vec3& n, const Vec3& l, float lift) const {
  const Vec4 clip = cam_.to_clip(q);
  if (!(clip.w > 0)) return 1.0f;
  const Vec3 s = cam_.clip_to_screen(clip);
  // The receiver's own layer, and a slope-scaled margin: over the texels the lookup mixes, a
  // surface tilted by θ from the light changes depth by a texel · tan θ each.
  const float c = std::max(std::abs(glm::dot(n, l)), kMinCos);
  const float depth = glm::dot(q - cam_.eye, cam_.forward);
  const float texel = cam_.orthographic() ? texel_scale_ : texel_scale_ * std::max(depth, 0.0f);
  const float own = std::max(height_ - lift, 0.0f) / c + kSlopeTexels * texel * std::sqrt(1.0f - c * c) / c;
  const float d = depth - own;
  const float tau = optical_depth(Vec2(s.x, s.y), d);
  return tau > 0 ? std::exp(-tau) : 1.0f;
}

}  // namespace pelt
