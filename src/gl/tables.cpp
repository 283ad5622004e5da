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

using D2 = glm::dvec2;

double point_segment(D2 p, D2 a, D2 b) {
  const D2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

bool segments_cross(D2 a, D2 b, D2 c, D2 d) {
  auto orient = [](D2 p, D2 q, D2 r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0));
}

// Smallest and largest distance from a segment to the points of a rectangle [lo, hi].
double min_distance(D2 a, D2 b, D2 lo, D2 hi) {
  auto inside = [&](D2 p) { return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y; };
  if (inside(a) || inside(b)) return 0;
  const D2 c[4] = {lo, D2(hi.x, lo.y), hi, D2(lo.x, hi.y)};
  double d = 1e300;
  for (int k = 0; k < 4; ++k) {
    if (segments_cross(a, b, c[k], c[(k + 1) % 4])) return 0;
    d = std::min(d, point_segment(c[k], a, b));
  }
  auto to_rect = [&](D2 p) { return glm::length(p - glm::clamp(p, lo, hi)); };
  return std::min({d, to_rect(a), to_rect(b)});
}
double max_distance(D2 a, D2 b, D2 lo, D2 hi) {  // convex in the point: largest at a corner
  return std::max({point_segment(lo, a, b), point_segment(hi, a, b), point_segment(D2(hi.x, lo.y), a, b),
                   point_segment(D2(lo.x, hi.y), a, b)});
}

}  // namespace

std::vector<uint32_t> hemisphere_table(const HemisphereInterpolator& h) {
  const std::vector<Vec2>& pts = h.points();
  const auto& tris = h.triangles();
  constexpr int G = 64;
  float extent = 1.0f;
  for (const Vec2& p : pts) extent = std::max({extent, std::abs(p.x), std::abs(p.y)});
  const float half = extent * 1.001f;
  const double cell_size = 2.0 * double(half) / G;
  auto cell_lo = [&](int x, int y) { return D2(-half + x * cell_size, -half + y * cell_size); };

  // Triangle records, in double as the interpolator builds them.
  std::vector<uint32_t> tri_words;
  struct Bary {
    D2 o;
    double m00, m01, m10, m11;
  };
  std::vector<Bary> bary;
  std::vector<std::vector<uint32_t>> cells(size_t(G) * G);
  auto cell = [&](double v) { return std::clamp(int(std::floor((v + half) / (2.0 * half) * G)), 0, G - 1); };
  for (size_t t = 0; t < tris.size(); ++t) {
    const D2 a(pts[tris[t][0]]), b(pts[tris[t][1]]), c(pts[tris[t][2]]);
    const D2 e1 = b - a, e2 = c - a;
    const double det = e1.x * e2.y - e1.y * e2.x;
    bary.push_back({a, e2.y / det, -e2.x / det, -e1.y / det, e1.x / det});
    const Bary& m = bary.back();
    tri_words.insert(tri_words.end(),
                     {fbits(float(a.x)), fbits(float(a.y)), fbits(float(m.m00)), fbits(float(m.m01)),
                      fbits(float(m.m10)), fbits(float(m.m11)), tris[t][0], tris[t][1], tris[t][2]});
    const double lo_x = std::min({a.x, b.x, c.x}), hi_x = std::max({a.x, b.x, c.x});
    const double lo_y = std::min({a.y, b.y, c.y}), hi_y = std::max({a.y, b.y, c.y});
    for (int y = cell(lo_y - 1e-4); y <= cell(hi_y + 1e-4); ++y)
      for (int x = cell(lo_x - 1e-4); x <= cell(hi_x + 1e-4); ++x)
        cells[size_t(y) * G + x].push_back(uint32_t(t));
  }
  // The triangle holding the cell's centre first: most lookups then test one triangle.
  for (int y = 0; y < G; ++y)
    for (int x = 0; x < G; ++x) {
      auto& list = cells[size_t(y) * G + x];
      const D2 c = cell_lo(x, y) + 0.5 * cell_size;
      std::stable_partition(list.begin(), list.end(), [&](uint32_t t) {
        const Bary& m = bary[t];
        const D2 q = c - m.o;
        const double b1 = m.m00 * q.x + m.m01 * q.y, b2 = m.m10 * q.x + m.m11 * q.y;
        return b1 >= 0 && b2 >= 0 && b1 + b2 <= 1;
      });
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
  // Per cell, the edges that can be nearest to a point of it: those whose smallest distance to
  // the cell is at most the smallest largest distance of any edge (a little slack for rounding).
  std::vector<std::vector<uint32_t>> cell_edges(size_t(G) * G);
  for (int y = 0; y < G; ++y)
    for (int x = 0; x < G; ++x) {
      const D2 lo = cell_lo(x, y), hi = lo + cell_size;
      double bound = 1e300;
      for (const auto& [a, b] : edges) bound = std::min(bound, max_distance(D2(pts[a]), D2(pts[b]), lo, hi));
      for (size_t e = 0; e < edges.size(); ++e)
        if (min_distance(D2(pts[edges[e].first]), D2(pts[edges[e].second]), lo, hi) <= bound + 1e-6)
          cell_edges[size_t(y) * G + x].push_back(uint32_t(e));
    }

  std::vector<uint32_t> out(12, 0);
  out[0] = uint32_t(pts.size());
  out[1] = uint32_t(tris.size());
  out[2] = uint32_t(edges.size());
  out[3] = uint32_t(G);
  out[4] = fbits(half);
  auto lists = [&](const std::vector<std::vector<uint32_t>>& l, int start_slot, int list_slot) {
    out[size_t(start_slot)] = uint32_t(out.size());
    uint32_t start = 0;
    for (const auto& c : l) {
      out.push_back(start);
      start += uint32_t(c.size());
    }
    out.push_back(start);
    out[size_t(list_slot)] = uint32_t(out.size());
    for (const auto& c : l) out.insert(out.end(), c.begin(), c.end());
  };
  out[5] = uint32_t(out.size());
  out.insert(out.end(), tri_words.begin(), tri_words.end());
  lists(cells, 6, 7);
  out[8] = uint32_t(out.size());
  for (const auto& [a, b] : edges) out.insert(out.end(), {a, b});
  out[9] = uint32_t(out.size());
  for (const Vec2& p : pts) out.insert(out.end(), {fbits(p.x), fbits(p.y)});
  lists(cell_edges, 10, 11);
  return out;
}

BtfTables btf_tables(const LowPassBtf& btf) {
  BtfTables t;
  const std::vector<uint32_t> v = hemisphere_table(HemisphereInterpolator(btf.views()));
  const std::vector<uint32_t> l = hemisphere_table(HemisphereInterpolator(btf.lights()));
  t.words = v;
  t.words.insert(t.words.end(), l.begin(), l.end());
  t.base[0] = 0, t.base[1] = uint32_t(v.size());
  std::copy(v.begin(), v.begin() + 12, t.header);
  std::copy(l.begin(), l.begin() + 12, t.header + 12);
  return t;
}

}  // namespace pelt::gl
