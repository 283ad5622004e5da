#include <pelt/sampling/preview.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pelt {
namespace {

struct View {
  Vec3 center, right, up, toward;  // toward: from the scene to the eye
  float scale;                     // pixels per world unit
  float cx, cy;

  // Pixel coordinates (x right, y down) and depth (larger = nearer the eye).
  Vec3 project(const Vec3& p) const {
    const Vec3 d = p - center;
    return Vec3(cx + scale * glm::dot(d, right), cy - scale * glm::dot(d, up), glm::dot(d, toward));
  }
};

View make_view(const Mesh& mesh, const PointPreviewDesc& desc) {
  View v;
  const Bounds b = mesh.bounds();
  v.center = b.center();
  const float az = radians(desc.azimuth_deg), el = radians(desc.elevation_deg);
  v.toward = Vec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
  v.right = normalize_or(glm::cross(Vec3(0, 1, 0), v.toward), Vec3(1, 0, 0));
  v.up = glm::cross(v.toward, v.right);
  const float radius = std::max(b.radius(), 1e-20f);
  v.scale = desc.zoom * 0.5f * float(std::min(desc.width, desc.height)) / (1.02f * radius);
  v.cx = 0.5f * float(desc.width);
  v.cy = 0.5f * float(desc.height);
  return v;
}

}  // namespace

Image render_point_preview(const Mesh& mesh, const SurfacePoints& points, const PointPreviewDesc& desc) {
  PELT_CHECK(desc.width > 0 && desc.height > 0 && desc.zoom > 0) << desc.width << "x" << desc.height;
  check_allocation(checked_mul(size_t(desc.width) * size_t(desc.height), 4 * sizeof(float)), "preview image");
  const View view = make_view(mesh, desc);
  const int w = desc.width, h = desc.height;
  Image img(w, h, 3, 1.0f);
  std::vector<float> depth(size_t(w) * size_t(h), -std::numeric_limits<float>::infinity());

  // The mesh: flat gray by the angle to the view, z-buffered.
  std::vector<Vec3> proj(mesh.positions.size());
  for (size_t i = 0; i < proj.size(); ++i) proj[i] = view.project(mesh.positions[i]);
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3& tri = mesh.triangles[t];
    const Vec3 a = proj[tri.x], b = proj[tri.y], c = proj[tri.z];
    const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (std::abs(area) < 1e-12f) continue;
    const float shade = 0.45f + 0.4f * std::abs(glm::dot(mesh.face_normal(t), view.toward));
    const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x})))),
              x1 = std::min(w - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y})))),
              y1 = std::min(h - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const float px = float(x) + 0.5f, py = float(y) + 0.5f;
        const float w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const float w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const float z = w0 * a.z + w1 * b.z + w2 * c.z;
        float& zb = depth[size_t(y) * w + x];
        if (z <= zb) continue;
        zb = z;
        float* px_rgb = img.pixel(x, y);
        px_rgb[0] = px_rgb[1] = px_rgb[2] = shade;
      }
  }

  // Dots (antialiased discs) and tilt segments, in front of the surface they sit on.
  const float bias = 0.01f * mesh.bounds().length();
  auto blend = [&](int x, int y, float z, float cover, const Vec3& rgb) {
    if (x < 0 || y < 0 || x >= w || y >= h || cover <= 0) return;
    if (z < depth[size_t(y) * w + x] - bias) return;
    float* p = img.pixel(x, y);
    for (int c = 0; c < 3; ++c) p[c] += (rgb[c] - p[c]) * std::min(cover, 1.0f);
  };
  const Vec3 dot_rgb(0.02f, 0.05f, 0.25f), tilt_rgb(0.75f, 0.12f, 0.05f);
  const float r = desc.dot_radius, seg = desc.tilt_length * mesh.bounds().length();
  for (size_t i = 0; i < points.size(); ++i) {
    if (glm::dot(points.normal[i], view.toward) <= 0.0f) continue;
    const Vec3 q = view.project(points.position[i]);
    if (seg > 0) {
      const Vec3 e = view.project(points.position[i] + seg * points.tilt[i]);
      const int steps = std::max(1, int(std::ceil(glm::length(Vec2(e) - Vec2(q)) * 2.0f)));
      for (int s = 0; s <= steps; ++s) {
        const Vec3 m = q + (e - q) * (float(s) / float(steps));
        blend(int(std::floor(m.x)), int(std::floor(m.y)), m.z, 0.8f, tilt_rgb);
      }
    }
    const int x0 = int(std::floor(q.x - r - 1)), x1 = int(std::ceil(q.x + r + 1));
    const int y0 = int(std::floor(q.y - r - 1)), y1 = int(std::ceil(q.y + r + 1));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const float d = glm::length(Vec2(float(x) + 0.5f - q.x, float(y) + 0.5f - q.y));
        blend(x, y, q.z, r + 0.5f - d, dot_rgb);
      }
  }
  return img;
}

Image side_by_side(const Image& a, const Image& b, int gap) {
  PELT_CHECK(a.height() == b.height() && a.channels() == b.channels() && gap >= 0);
  Image out(a.width() + gap + b.width(), a.height(), a.channels(), 1.0f);
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x)
      for (int c = 0; c < a.channels(); ++c) out.at(x, y, c) = a.at(x, y, c);
    for (int x = 0; x < b.width(); ++x)
      for (int c = 0; c < b.channels(); ++c) out.at(a.width() + gap + x, y, c) = b.at(x, y, c);
  }
  return out;
}

}  // namespace pelt
