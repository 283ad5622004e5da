#include <pelt/gl/tables.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>
#include <utility>

namespace pelt::gl {

namespace {
uint32_t fbits(float f) {
  return std::bit_cast<uint32_t>(f);
}
}  // namespace

std::vector<uint32_t> hemisphere_table(const HemisphereInterpolator& h) {
  const std::vector<Vec2>& pts = h.points();
  const auto& tris = h.triangles();
  constexpr int G = 32;
  float extent = 1.0f;
  for (const Vec2& p : pts) extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
  const float half = extent * 1.001f;

  // Triangle records, in double as the interpolator builds them.
  std::vector<uint32_t> tri_words;
  std::vector<std::vector<uint32_t>> cells(size_t(G) * G);
  auto cell = [&](double v) { return std::clamp(int(std::floor((v + half) / (2.0 * half) * G)), 0, G - 1); };
  for (size_t t = 0; t < tris.size(); ++t) {
    const glm::dvec2 a(pts[tris[t][0]]), b(pts[tris[t][1]]), c(pts[tris[t][2]]);
    const glm::dvec2 e1 = b - a, e2 = c - a;
    const double det = e1.x * e2.y - e1.y * e2.x;
    const float m[4] = {float(e2.y / det), float(-e2.x / det), float(-e1.y / det), float(e1.x / det)};
    tri_words.insert(tri_words.end(), {fbits(float(a.x)), fbits(float(a.y)), fbits(m[0]), fbits(m[1]),
                                       fbits(m[2]), fbits(m[3]), tris[t][0], tris[t][1], tris[t][2]});
    const double lo_x = std::min({a.x, b.x, c.x}), hi_x = std::max({a.x, b.x, c.x});
    const double lo_y = std::min({a.y, b.y, c.y}), hi_y = std::max({a.y, b.y, c.y});
    for (int y = cell(lo_y - 1e-4); y <= cell(hi_y + 1e-4); ++y)
      for (int x = cell(lo_x - 1e-4); x <= cell(hi_x + 1e-4); ++x)
        cells[size_t(y) * G + x].push_back(uint32_t(t));
  }

  // Boundary edges: used by one triangle only, or the sorted polyline of collinear samples.
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  if (!tris.empty()) {
    std::map<std::pair<uint32_t, uint32_t>, int> uses;
    for (const auto& t : tris)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
        uses[{std::min(a, b), std::max(a, b)}]++;
      }
    for (const auto& [e, n] : uses)
      if (n == 1) edges.push_back(e);
  } else if (pts.size() > 1) {
    std::vector<uint32_t> order(pts.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = uint32_t(i);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      return pts[a].x < pts[b].x || (pts[a].x == pts[b].x && pts[a].y < pts[b].y);
    });
    for (size_t i = 0; i + 1 < order.size(); ++i) edges.emplace_back(order[i], order[i + 1]);
  }

  std::vector<uint32_t> out(10, 0);
  out[0] = uint32_t(pts.size());
  out[1] = uint32_t(tris.size());
  out[2] = uint32_t(edges.size());
  out[3] = uint32_t(G);
  out[4] = fbits(half);
  out[5] = uint32_t(out.size());
  out.insert(out.end(), tri_words.begin(), tri_words.end());
  out[6] = uint32_t(out.size());
  uint32_t start = 0;
  for (const auto& c : cells) {
    out.push_back(start);
    start += uint32_t(c.size());
  }
  out.push_back(start);
  out[7] = uint32_t(out.size());
  for (const auto& c : cells) out.insert(out.end(), c.begin(), c.end());
  out[8] = uint32_t(out.size());
  for (const auto& [a, b] : edges) out.insert(out.end(), {a, b});
  out[9] = uint32_t(out.size());
  for (const Vec2& p : pts) out.insert(out.end(), {fbits(p.x), fbits(p.y)});
  return out;
}

}  // namespace pelt::gl
