#include <pelt/sampling/nearest_surface.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <cmath>

namespace pelt {

Vec3 closest_on_triangle(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary) {
  // The Voronoi regions of the vertices, then of the edges, else the face (Ericson 5.1.5).
  const Vec3 ab = b - a, ac = c - a, ap = q - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return bary = Vec3(1, 0, 0), a;
  const Vec3 bp = q - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return bary = Vec3(0, 1, 0), b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const float v = d1 / (d1 - d3);
    return bary = Vec3(1 - v, v, 0), a + v * ab;
  }
  const Vec3 cp = q - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return bary = Vec3(0, 0, 1), c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const float w = d2 / (d2 - d6);
    return bary = Vec3(1 - w, 0, w), a + w * ac;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return bary = Vec3(0, 1 - w, w), b + w * (c - b);
  }
  const float denom = 1.0f / (va + vb + vc);
  const float v = vb * denom, w = vc * denom;
  bary = Vec3(1 - v - w, v, w);
  return a + v * ab + w * ac;
}

NearestTriangle::NearestTriangle(const Mesh& mesh, uint32_t first, uint32_t count) : mesh_(mesh) {
  PELT_CHECK(size_t(first) + count <= mesh.triangles.size()) << first << "+" << count;
  Bounds b;
  for (uint32_t t = first; t < first + count; ++t)
    for (int k = 0; k < 3; ++k) b.extend(mesh.positions[mesh.triangles[t][k]]);
  if (count == 0) b.extend(Vec3(0));
  // About two triangles a cell: cells of side (volume / count)^(1/3), at most 128 a side.
  const Vec3 ext = glm::max(b.extent(), Vec3(1e-6f * std::max(1e-6f, b.length())));
  cell_ = std::cbrt(ext.x * ext.y * ext.z / std::max(1.0f, 0.5f * float(count)));
  cell_ = std::max({cell_, ext.x / 128, ext.y / 128, ext.z / 128});
  origin_ = b.min;
  dims_ = glm::max(glm::ivec3(1), glm::ivec3(glm::ceil(ext / cell_)));
  const size_t cells = size_t(dims_.x) * dims_.y * dims_.z;
  std::vector<uint32_t> counts(cells + 1, 0);
  // Two passes over the triangles' boxes: count per cell, then fill (compressed rows).
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (size_t c = 0; c < cells; ++c) counts[c + 1] += counts[c];
      start_ = counts;
      tris_.resize(counts[cells]);
    }
    for (uint32_t t = first; t < first + count; ++t) {
      Bounds tb;
      for (int k = 0; k < 3; ++k) tb.extend(mesh.positions[mesh.triangles[t][k]]);
      const IVec2 sx = span(0, tb.min.x, tb.max.x), sy = span(1, tb.min.y, tb.max.y),
                  sz = span(2, tb.min.z, tb.max.z);
      for (int z = sz.x; z <= sz.y; ++z)
        for (int y = sy.x; y <= sy.y; ++y)
          for (int x = sx.x; x <= sx.y; ++x) {
            const size_t c = (size_t(z) * dims_.y + y) * dims_.x + x;
            if (pass == 0)
              ++counts[c + 1];
            else
              tris_[counts[c]++] = t;
          }
    }
  }
}

IVec2 NearestTriangle::span(int axis, float lo, float hi) const {
  auto cell = [&](float v) {
    return std::clamp(int(std::floor((v - origin_[axis]) / cell_)), 0, dims_[axis] - 1);
  };
  return IVec2(cell(lo), cell(hi));
}

NearestTriangle::Hit NearestTriangle::find(const Vec3& q, float limit) const {
  Hit best;
  if (tris_.empty()) return best;
  const glm::ivec3 c(span(0, q.x, q.x).x, span(1, q.y, q.y).x, span(2, q.z, q.z).x);
  const int max_r = std::max({dims_.x, dims_.y, dims_.z});
  for (int r = 0; r <= max_r; ++r) {
    // The cells of shell r: Chebyshev distance exactly r from c.
    for (int z = c.z - r; z <= c.z + r; ++z) {
      if (z < 0 || z >= dims_.z) continue;
      for (int y = c.y - r; y <= c.y + r; ++y) {
        if (y < 0 || y >= dims_.y) continue;
        const bool face = std::abs(z - c.z) == r || std::abs(y - c.y) == r;
        for (int x = c.x - r; x <= c.x + r; x += face ? 1 : std::max(1, 2 * r)) {
          if (x < 0 || x >= dims_.x) continue;
          const size_t cell = (size_t(z) * dims_.y + y) * dims_.x + x;
          for (uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
            const glm::uvec3 t = mesh_.triangles[tris_[k]];
            Vec3 bary;
            const Vec3 p = closest_on_triangle(q, mesh_.positions[t[0]], mesh_.positions[t[1]],
                                               mesh_.positions[t[2]], bary);
            const float d = glm::length(p - q);
            if (d < best.distance) best = Hit{tris_[k], p, bary, d};
          }
        }
      }
    }
    // Every cell not yet searched is at least r cells' widths from q's (clamped) cell.
    const float reach = float(r) * cell_;
    if (best.distance <= reach || reach > limit) break;
  }
  return best;
}

}  // namespace pelt
