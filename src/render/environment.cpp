#include <pelt/render/environment.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <cmath>

namespace pelt {
namespace {

// Bilinear lookup in an image at (u, v) in [0, 1]^2, wrapping in u, clamped in v; the first three
// channels (gray repeated).
Vec3 sample_image(const Image& img, Vec2 uv) {
  const int w = img.width(), h = img.height(), nc = img.channels();
  const float x = uv.x * float(w) - 0.5f, y = std::clamp(uv.y * float(h) - 0.5f, 0.0f, float(h - 1));
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  const int x0 = ((int(fx0) % w) + w) % w, x1 = (x0 + 1) % w;
  const int y0 = int(fy0), y1 = std::min(y0 + 1, h - 1);
  auto px = [&](int xi, int yi) {
    const float* p = img.pixel(xi, yi);
    return nc >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
  };
  return (1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x1, y0)) +
         fy * ((1 - fx) * px(x0, y1) + fx * px(x1, y1));
}

}  // namespace

Environment::Environment(const std::vector<LightDesc>& entries, const std::vector<const Image*>& images,
                         const Vec3& up) {
  PELT_CHECK(entries.size() == images.size()) << entries.size() << " entries, " << images.size() << " images";
  up_ = normalize_or(up, Vec3(0, 1, 0));
  const Vec3 z(0, 0, 1);
  Vec3 f = z - glm::dot(z, up_) * up_;
  if (glm::dot(f, f) < 1e-6f) f = Vec3(0, -1, 0) - glm::dot(Vec3(0, -1, 0), up_) * up_;
  forward_ = glm::normalize(f);
  right_ = glm::cross(up_, forward_);
  for (size_t i = 0; i < entries.size(); ++i) {
    PELT_CHECK(entries[i].type == LightType::Environment) << "entry " << i << " is not an environment";
    PELT_CHECK(entries[i].environment != EnvironmentKind::Image || (images[i] && !images[i]->empty()))
        << "entry " << i << " has no image";
    entries_.push_back({entries[i], images[i]});
  }

  // The radiance raster: per cell its direction, solid angle and radiance. Images are
  // area-averaged into the cells (each pixel into the cell holding its centre, weighted by its
  // solid angle) when they have at least one pixel per cell, else sampled at the cell centres.
  constexpr int SW = kSourceWidth, SH = kSourceHeight;
  std::vector<Vec3> dir(size_t(SW) * SH), rad(size_t(SW) * SH, Vec3(0));
  std::vector<float> omega(size_t(SW) * SH);
  for (int y = 0; y < SH; ++y) {
    const float v = (float(y) + 0.5f) / float(SH);
    for (int x = 0; x < SW; ++x) {
      const size_t i = size_t(y) * SW + size_t(x);
      dir[i] = direction_at(Vec2((float(x) + 0.5f) / float(SW), v));
      omega[i] = std::sin(kPi * v);  // the common factor (2π / SW)(π / SH) cancels below
    }
  }
  for (const Entry& e : entries_) {
    const bool averaged =
        e.desc.environment == EnvironmentKind::Image && e.image->width() >= SW && e.image->height() >= SH;
    if (!averaged) {
      for (size_t i = 0; i < dir.size(); ++i) rad[i] += entry_radiance(e, dir[i]);
      continue;
    }
    const Image& img = *e.image;
    const int nc = img.channels();
    std::vector<Vec3> sum(dir.size(), Vec3(0));
    std::vector<double> wsum(dir.size(), 0.0);
    // The image's u is the world's u plus the rotation (see entry_radiance).
    const double shift = double(e.desc.rotation_deg) / 360.0;
    for (int y = 0; y < img.height(); ++y) {
      const double v = (y + 0.5) / img.height();
      const int cy = std::min(SH - 1, int(v * SH));
      const float w = float(std::sin(kPi * v));
      for (int x = 0; x < img.width(); ++x) {
        double u = (x + 0.5) / img.width() - shift;
        u -= std::floor(u);
        const int cx = std::min(SW - 1, int(u * SW));
        const float* p = img.pixel(x, y);
        const Vec3 c = nc >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]);
        const size_t i = size_t(cy) * SW + size_t(cx);
        sum[i] += w * c, wsum[i] += w;
      }
    }
    for (size_t i = 0; i < dir.size(); ++i)
      rad[i] += wsum[i] > 0 ? e.desc.intensity * sum[i] / float(wsum[i]) : entry_radiance(e, dir[i]);
  }

  // The cosine prefilter, normalised by its own kernel sum.
  map_.assign(size_t(kMapWidth) * kMapHeight * 3, 0.0f);
  for (int y = 0; y < kMapHeight; ++y) {
    for (int x = 0; x < kMapWidth; ++x) {
      const Vec3 n = direction_at(Vec2((float(x) + 0.5f) / kMapWidth, float(y) / float(kMapHeight - 1)));
      DVec3 acc(0);
      double k = 0;
      for (size_t i = 0; i < dir.size(); ++i) {
        const float c = glm::dot(n, dir[i]);
        if (c <= 0) continue;
        const double w = double(c) * omega[i];
        acc += w * DVec3(rad[i]);
        k += w;
      }
      float* out = &map_[(size_t(y) * kMapWidth + size_t(x)) * 3];
      for (int c = 0; c < 3; ++c) out[c] = k > 0 ? float(acc[c] / k) : 0.0f;
    }
  }
}

Vec2 Environment::map_coords(const Vec3& d) const {
  const Vec3 n = normalize_or(d, up_);
  float u = 0.5f + std::atan2(glm::dot(n, right_), -glm::dot(n, forward_)) / (2 * kPi);
  u -= std::floor(u);
  const float v = std::acos(std::clamp(glm::dot(n, up_), -1.0f, 1.0f)) / kPi;
  return Vec2(u >= 1.0f ? 0.0f : u, v);
}

Vec3 Environment::direction_at(Vec2 uv) const {
  const float psi = (uv.x - 0.5f) * 2 * kPi, theta = uv.y * kPi;
  const float s = std::sin(theta);
  return std::cos(theta) * up_ + s * (std::sin(psi) * right_ - std::cos(psi) * forward_);
}

Vec3 Environment::entry_radiance(const Entry& e, const Vec3& d) const {
  const LightDesc& ld = e.desc;
  switch (ld.environment) {
    case EnvironmentKind::Constant:
      return ld.intensity * ld.color;
    case EnvironmentKind::Sky: {
      const float t = glm::dot(glm::normalize(d), up_);
      return ld.intensity * (t >= 0 ? ld.horizon + (ld.zenith - ld.horizon) * t : ld.ground);
    }
    case EnvironmentKind::Image: {
      Vec2 uv = map_coords(d);
      uv.x += ld.rotation_deg / 360.0f;  // turning the entry by +α moves its features to u − α/360
      uv.x -= std::floor(uv.x);
      return ld.intensity * sample_image(*e.image, uv);
    }
  }
  return Vec3(0);
}

Vec3 Environment::radiance(const Vec3& d) const {
  Vec3 sum(0);
  for (const Entry& e : entries_) sum += entry_radiance(e, d);
  return sum;
}

Vec3 Environment::irradiance(const Vec3& n) const {
  const Vec2 uv = map_coords(n);
  const int w = kMapWidth, h = kMapHeight;
  const float x = uv.x * float(w) - 0.5f, y = std::clamp(uv.y * float(h - 1), 0.0f, float(h - 1));
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  const int x0 = (int(fx0) + w) % w, x1 = (x0 + 1) % w;
  const int y0 = int(fy0), y1 = std::min(y0 + 1, h - 1);
  auto px = [&](int xi, int yi) {
    const float* p = &map_[(size_t(yi) * w + size_t(xi)) * 3];
    return Vec3(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * px(x0, y0) + fx * px(x1, y0)) +
         fy * ((1 - fx) * px(x0, y1) + fx * px(x1, y1));
}

}  // namespace pelt
