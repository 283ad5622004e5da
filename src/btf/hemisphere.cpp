#include <pelt/btf/hemisphere.h>

#include <pelt/core/error.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace pelt {
namespace {

using D2 = glm::dvec2;

double orient(D2 a, D2 b, D2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// > 0 when d lies inside the circumcircle of the counter-clockwise triangle (a, b, c).
double incircle(D2 a, D2 b, D2 c, D2 d) {
  const D2 ad = a - d, bd = b - d, cd = c - d;
  const double a2 = glm::dot(ad, ad), b2 = glm::dot(bd, bd), c2 = glm::dot(cd, cd);
  return ad.x * (bd.y * c2 - b2 * cd.y) - ad.y * (bd.x * c2 - b2 * cd.x) + a2 * (bd.x * cd.y - bd.y * cd.x);
}

constexpr double kOrientEps = 1e-12;
constexpr double kCircleEps = 1e-12;

using Tri3 = std::array<int, 3>;

// The points' indices sorted lexicographically (x, then y).
std::vector<int> sorted_order(const std::vector<D2>& p) {
  std::vector<int> s(p.size());
  std::iota(s.begin(), s.end(), 0);
  std::sort(s.begin(), s.end(),
            [&](int a, int b) { return p[a].x < p[b].x || (p[a].x == p[b].x && p[a].y < p[b].y); });
  return s;
}

// The first triangles: the collinear chain s[0..k-1] fanned to s[k], the first point off its
// line; `hull` becomes their boundary, counter-clockwise.
void start_sweep(const std::vector<D2>& p, const std::vector<int>& s, int k, std::vector<Tri3>& tris,
                 std::vector<int>& hull) {
  const bool left = orient(p[s[0]], p[s[k - 1]], p[s[k]]) > 0;
  for (int i = 0; i + 1 < k; ++i) {
    if (left)
      tris.push_back({s[i], s[i + 1], s[k]});
    else
      tris.push_back({s[i + 1], s[i], s[k]});
  }
  hull.clear();
  if (left) {
    for (int i = 0; i < k; ++i) hull.push_back(s[i]);
    hull.push_back(s[k]);
  } else {
    hull.push_back(s[0]);
    hull.push_back(s[k]);
    for (int i = k - 1; i >= 1; --i) hull.push_back(s[i]);
  }
}

// Adds point q (right of every point so far) by joining it to the hull edges it sees.
void sweep_point(const std::vector<D2>& p, int q, std::vector<Tri3>& tris, std::vector<int>& hull) {
  const int h = int(hull.size());
  std::vector<char> vis(static_cast<size_t>(h));
  bool any = false;
  for (int i = 0; i < h; ++i) {
    vis[i] = orient(p[hull[i]], p[hull[(i + 1) % h]], p[q]) < -kOrientEps;
    any = any || vis[i];
  }
  PELT_CHECK(any) << "no hull edge visible from direction " << q;
  // The visible edges form one run; find its first edge (visible, previous one not).
  int first = 0;
  while (first < h && !(vis[first] && !vis[(first + h - 1) % h])) ++first;
  PELT_CHECK(first < h) << "every hull edge visible from direction " << q;
  int last = first;
  while (vis[(last + 1) % h]) last = (last + 1) % h;
  for (int i = first;; i = (i + 1) % h) {
    tris.push_back({hull[(i + 1) % h], hull[i], q});
    if (i == last) break;
  }
  // New hull: ... hull[first], q, hull[last + 1], ...
  std::vector<int> nh;
  for (int i = (last + 1) % h;; i = (i + 1) % h) {
    nh.push_back(hull[i]);
    if (i == first) break;
  }
  nh.push_back(q);
  hull = std::move(nh);
}

// Lawson flips until every interior edge is locally Delaunay.
void delaunay_flips(const std::vector<D2>& p, std::vector<Tri3>& tris) {
  for (int pass = 0;; ++pass) {
    PELT_CHECK(pass < 100000) << "Delaunay flips did not converge";
    std::map<std::pair<int, int>, int> edge;  // directed edge (a, b) -> triangle holding it
    for (int t = 0; t < int(tris.size()); ++t) {
      for (int e = 0; e < 3; ++e) edge[{tris[t][e], tris[t][(e + 1) % 3]}] = t;
    }
    std::vector<char> touched(tris.size(), 0);
    int flips = 0;
    for (int t = 0; t < int(tris.size()); ++t) {
      for (int e = 0; e < 3 && !touched[t]; ++e) {
        const int a = tris[t][e], b = tris[t][(e + 1) % 3], c = tris[t][(e + 2) % 3];
        const auto it = edge.find({b, a});
        if (it == edge.end() || touched[it->second]) continue;
        const int t2 = it->second;
        int d = -1;
        for (int v : tris[t2]) {
          if (v != a && v != b) d = v;
        }
        if (incircle(p[a], p[b], p[c], p[d]) <= kCircleEps) continue;
        if (orient(p[a], p[d], p[c]) <= kOrientEps || orient(p[d], p[b], p[c]) <= kOrientEps) continue;
        tris[t] = {a, d, c};
        tris[t2] = {d, b, c};
        touched[t] = touched[t2] = 1;
        ++flips;
      }
    }
    if (flips == 0) break;
  }
}

// Sweep triangulation of the convex hull of `p` (points sorted lexicographically), then Lawson
// flips to the Delaunay triangulation. Returns false (and the sorted order in `hull`) when all
// points are collinear.
bool triangulate(const std::vector<D2>& p, std::vector<Tri3>& tris, std::vector<int>& hull) {
  const int n = int(p.size());
  const std::vector<int> s = sorted_order(p);
  int k = 2;
  while (k < n && std::abs(orient(p[s[0]], p[s[1]], p[s[k]])) <= kOrientEps) ++k;
  if (n < 3 || k == n) {
    hull = s;
    return false;
  }
  start_sweep(p, s, k, tris, hull);
  for (int j = k + 1; j < n; ++j) sweep_point(p, s[j], tris, hull);
  delaunay_flips(p, tris);
  return true;
}

double point_segment(D2 p, D2 a, D2 b) {
  const D2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

bool segments_cross(D2 a, D2 b, D2 c, D2 d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0));
}

// Smallest and largest distance from the segment (a, b) to the points of the rectangle [lo, hi].
double min_distance(D2 a, D2 b, D2 lo, D2 hi) {
  auto inside = [&](D2 q) { return q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y; };
  if (inside(a) || inside(b)) return 0;
  const D2 c[4] = {lo, D2(hi.x, lo.y), hi, D2(lo.x, hi.y)};
  double d = 1e300;
  for (int k = 0; k < 4; ++k) {
    if (segments_cross(a, b, c[k], c[(k + 1) % 4])) return 0;
    d = std::min(d, point_segment(c[k], a, b));
  }
  auto to_rect = [&](D2 q) { return glm::length(q - glm::clamp(q, lo, hi)); };
  return std::min({d, to_rect(a), to_rect(b)});
}
double max_distance(D2 a, D2 b, D2 lo, D2 hi) {  // convex in the point: largest at a corner
  return std::max({point_segment(lo, a, b), point_segment(hi, a, b), point_segment(D2(hi.x, lo.y), a, b),
                   point_segment(D2(lo.x, hi.y), a, b)});
}

}  // namespace

Vec3 direction_from_angles(float theta_deg, float phi_deg) {
  const double t = double(theta_deg) * std::numbers::pi / 180.0,
               f = double(phi_deg) * std::numbers::pi / 180.0;
  return Vec3(float(std::sin(t) * std::cos(f)), float(std::sin(t) * std::sin(f)), float(std::cos(t)));
}

Vec3 HemiDirection::vector() const {
  return direction_from_angles(theta_deg, phi_deg);
}

namespace {

// atan2(y, x) for y >= 0 (an angle in [0, π]): an odd polynomial for atan on [0, 1] (least squares
// on Chebyshev nodes, largest error 2.7e-7 rad, below float's resolution of the angles it
// returns) after reducing the argument by symmetry. Two of these per shaded pixel block made
// libm's atan2f a visible part of the BTF pass.
float atan2_upper(float y, float x) {
  const float ax = std::abs(x);
  const float lo = std::min(ax, y), hi = std::max(ax, y);
  const float t = hi > 0 ? lo / hi : 0.0f, t2 = t * t;
  float r = 0.00684246651f;
  r = r * t2 - 0.0337254232f;
  r = r * t2 + 0.0798105618f;
  r = r * t2 - 0.132474843f;
  r = r * t2 + 0.198132024f;
  r = r * t2 - 0.333183015f;
  r = r * t2 + 0.999996634f;
  r *= t;
  // Selects rather than branches: which octant a lookup falls in is close to random.
  const float r1 = 0.5f * kPi - r;
  r = y > ax ? r1 : r;
  const float r2 = kPi - r;
  return x < 0 ? r2 : r;
}

}  // namespace

Vec2 disc_point(const Vec3& d) {
  const float rho = std::sqrt(d.x * d.x + d.y * d.y);
  if (!(rho > 1e-12f)) return d.z >= 0 ? Vec2(0, 0) : Vec2(2, 0);  // straight down: any point at θ = 180°
  const float theta = atan2_upper(rho, d.z);
  const float s = theta / (rho * (0.5f * kPi));
  return Vec2(d.x * s, d.y * s);
}

namespace {

// The lookup grid's cells: G x G over [-half, half]^2.
struct CellGrid {
  static constexpr int G = HemisphereInterpolator::kGrid;
  double half, cell_size;
  explicit CellGrid(float grid_half) : half(grid_half), cell_size(2.0 * half / G) {}
  D2 cell_lo(int x, int y) const { return D2(-half + x * cell_size, -half + y * cell_size); }
  int cell(double v) const { return std::clamp(int(std::floor((v + half) / (2.0 * half) * G)), 0, G - 1); }
};

// Per-cell lists as one array of items and G * G + 1 starts.
void flatten(const std::vector<std::vector<uint16_t>>& lists, std::vector<uint32_t>& starts,
             std::vector<uint16_t>& items) {
  starts.assign(1, 0);
  for (const auto& c : lists) {
    items.insert(items.end(), c.begin(), c.end());
    starts.push_back(uint32_t(items.size()));
  }
}

// The directions' disc points, projected in double from the angles so samples land exactly
// where their names say; checks they are in range and distinct.
std::vector<D2> disc_points(const std::vector<HemiDirection>& dirs) {
  PELT_CHECK(!dirs.empty() && dirs.size() < 65536) << dirs.size() << " directions";
  std::vector<D2> p;
  for (const HemiDirection& d : dirs) {
    PELT_CHECK(d.theta_deg >= 0 && d.theta_deg < 180) << "theta " << d.theta_deg;
    const double r = double(d.theta_deg) / 90.0, f = double(d.phi_deg) * std::numbers::pi / 180.0;
    p.emplace_back(r * std::cos(f), r * std::sin(f));
  }
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) {
      PELT_CHECK(glm::length(p[i] - p[j]) > 1e-6) << "directions " << i << " and " << j << " coincide";
    }
  }
  return p;
}

}  // namespace

HemisphereInterpolator::HemisphereInterpolator(const std::vector<HemiDirection>& dirs) {
  const std::vector<D2> p = disc_points(dirs);
  for (const D2& q : p) points_.emplace_back(Vec2(q));
  double extent = 1.0;
  for (const D2& q : p) extent = std::max({extent, std::abs(q.x), std::abs(q.y)});
  grid_half_ = float(extent * 1.001);
  cell_scale_ = float(kGrid) / (2.0f * grid_half_);
  const size_t cells = size_t(kGrid) * kGrid;
  if (p.size() == 1) {
    hull_ = {0};
    flatten(std::vector<std::vector<uint16_t>>(cells), cell_start_, cell_tris_);
    flatten(std::vector<std::vector<uint16_t>>(cells), cell_edge_start_, cell_edges_);
    return;
  }
  std::vector<std::array<int, 3>> tris;
  std::vector<int> hull;
  hull_closed_ = triangulate(p, tris, hull);
  for (int h : hull) hull_.push_back(uint16_t(h));
  flatten(file_triangles(p, tris), cell_start_, cell_tris_);
  flatten(file_boundary(p), cell_edge_start_, cell_edges_);
}

// Keeps the triangles that are not slivers (tris_, tri_data_) and lists per cell the ones that
// overlap it, the triangle holding the cell's centre first: most lookups then test one triangle.
std::vector<std::vector<uint16_t>> HemisphereInterpolator::file_triangles(
    const std::vector<glm::dvec2>& p, const std::vector<std::array<int, 3>>& tris) {
  const CellGrid grid(grid_half_);
  const int G = kGrid;
  std::vector<std::vector<uint16_t>> cells(size_t(G) * G);
  std::vector<std::array<double, 4>> bary;  // double barycentric matrices, for the cell centres
  for (const Tri3& t : tris) {
    const D2 a = p[t[0]], b = p[t[1]], c = p[t[2]];
    const D2 e1 = b - a, e2 = c - a;
    const double det = e1.x * e2.y - e1.y * e2.x;
    if (!(det > 1e-14)) continue;  // a sliver on a straight hull side: the hull clamp covers it
    const uint16_t ti = uint16_t(tris_.size());
    tris_.push_back({uint16_t(t[0]), uint16_t(t[1]), uint16_t(t[2])});
    tri_data_.push_back(
        {Vec2(a), float(e2.y / det), float(-e2.x / det), float(-e1.y / det), float(e1.x / det)});
    bary.push_back({e2.y / det, -e2.x / det, -e1.y / det, e1.x / det});
    const double lo_x = std::min({a.x, b.x, c.x}), hi_x = std::max({a.x, b.x, c.x});
    const double lo_y = std::min({a.y, b.y, c.y}), hi_y = std::max({a.y, b.y, c.y});
    for (int y = grid.cell(lo_y - 1e-4); y <= grid.cell(hi_y + 1e-4); ++y)
      for (int x = grid.cell(lo_x - 1e-4); x <= grid.cell(hi_x + 1e-4); ++x)
        cells[size_t(y) * G + x].push_back(ti);
  }
  for (int y = 0; y < G; ++y)
    for (int x = 0; x < G; ++x) {
      const D2 c = grid.cell_lo(x, y) + 0.5 * grid.cell_size;
      auto& list = cells[size_t(y) * G + x];
      std::stable_partition(list.begin(), list.end(), [&](uint16_t t) {
        const D2 q = c - D2(tri_data_[t].origin);
        const double b1 = bary[t][0] * q.x + bary[t][1] * q.y, b2 = bary[t][2] * q.x + bary[t][3] * q.y;
        return b1 >= 0 && b2 >= 0 && b1 + b2 <= 1;
      });
    }
  return cells;
}

// Boundary edges in hull order (edges_, edge_data_), and per cell the ones that can be nearest
// to a point of it.
std::vector<std::vector<uint16_t>> HemisphereInterpolator::file_boundary(const std::vector<glm::dvec2>& p) {
  const CellGrid grid(grid_half_);
  const int G = kGrid;
  std::vector<std::vector<uint16_t>> cell_edges(size_t(G) * G);
  const int h = int(hull_.size());
  for (int e = 0; e < (hull_closed_ ? h : h - 1); ++e) edges_.push_back({hull_[e], hull_[(e + 1) % h]});
  for (const auto& e : edges_) {
    const Vec2 a = points_[e[0]], ab = points_[e[1]] - a;
    edge_data_.push_back({a, ab, glm::dot(ab, ab)});
  }
  for (int y = 0; y < G; ++y)
    for (int x = 0; x < G; ++x) {
      const D2 lo = grid.cell_lo(x, y), hi = lo + grid.cell_size;
      double bound = 1e300;
      for (const auto& e : edges_) bound = std::min(bound, max_distance(p[e[0]], p[e[1]], lo, hi));
      for (size_t e = 0; e < edges_.size(); ++e)
        if (min_distance(p[edges_[e][0]], p[edges_[e][1]], lo, hi) <= bound + 1e-6)
          cell_edges[size_t(y) * G + x].push_back(uint16_t(e));
    }
  return cell_edges;
}

int HemisphereInterpolator::cell_of(Vec2 p) const {
  const float s = cell_scale_;
  const float fx = std::floor((p.x + grid_half_) * s), fy = std::floor((p.y + grid_half_) * s);
  if (!(fx >= 0 && fy >= 0 && fx < float(kGrid) && fy < float(kGrid))) return -1;
  return int(fy) * kGrid + int(fx);
}

bool HemisphereInterpolator::in_tri(int t, Vec2 p, DirWeights& w) const {
  const Tri& d = tri_data_[size_t(t)];
  const Vec2 q = p - d.origin;
  float b1 = d.m00 * q.x + d.m01 * q.y;
  float b2 = d.m10 * q.x + d.m11 * q.y;
  float b0 = 1.0f - b1 - b2;
  constexpr float eps = -1e-5f;
  if (b0 < eps || b1 < eps || b2 < eps) return false;
  b0 = std::max(b0, 0.0f), b1 = std::max(b1, 0.0f), b2 = std::max(b2, 0.0f);
  const float inv = 1.0f / (b0 + b1 + b2);
  const auto& tri = tris_[size_t(t)];
  w.count = 0;
  const float b[3] = {b0 * inv, b1 * inv, b2 * inv};
  for (int i = 0; i < 3; ++i) {
    if (b[i] > 0) {
      w.index[w.count] = tri[i];
      w.weight[w.count] = b[i];
      ++w.count;
    }
  }
  return true;
}

DirWeights HemisphereInterpolator::hull_clamp(Vec2 p, int c) const {
  DirWeights w;
  // The nearest boundary edge: among the cell's candidates, or all of them outside the grid.
  // Candidates keep the boundary's order, so ties resolve as a full search would.
  const uint32_t k0 = c >= 0 ? cell_edge_start_[size_t(c)] : 0;
  const uint32_t k1 = c >= 0 ? cell_edge_start_[size_t(c) + 1] : uint32_t(edges_.size());
  float best = INFINITY, best_t = 0;
  size_t best_e = 0;
  for (uint32_t k = k0; k < k1; ++k) {
    const size_t e = c >= 0 ? cell_edges_[k] : k;
    const EdgeData& d = edge_data_[e];
    const Vec2 a = d.a, ab = d.ab;
    const float len2 = d.len2;
    const float t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
    const Vec2 q = a + t * ab;
    const float d2 = glm::dot(p - q, p - q);
    if (d2 < best) best = d2, best_t = t, best_e = e;
  }
  const uint16_t ia = edges_[best_e][0], ib = edges_[best_e][1];
  if (best_t < 1.0f) w.index[w.count] = ia, w.weight[w.count] = 1.0f - best_t, ++w.count;
  if (best_t > 0.0f) w.index[w.count] = ib, w.weight[w.count] = best_t, ++w.count;
  return w;
}

// Whether p lies on the inner side of every boundary edge (false for an open polyline). The
// cell's candidate edges first: a point outside the hull is outside its nearest edge, one of
// them, so the test usually ends there; the answer does not depend on the order.
bool HemisphereInterpolator::inside_hull(Vec2 p, int c) const {
  if (!hull_closed_) return false;
  auto inner = [&](size_t e) {
    const EdgeData& d = edge_data_[e];
    return d.ab.x * (p.y - d.a.y) - d.ab.y * (p.x - d.a.x) >= 0;
  };
  for (uint32_t k = cell_edge_start_[size_t(c)]; k < cell_edge_start_[size_t(c) + 1]; ++k)
    if (!inner(cell_edges_[k])) return false;
  for (size_t e = 0; e < edge_data_.size(); ++e)
    if (!inner(e)) return false;
  return true;
}

DirWeights HemisphereInterpolator::weights_at(Vec2 p) const {
  DirWeights w;  // every path returns w, so it is built in the caller's result
  if (points_.size() == 1) {
    w.count = 1, w.index[0] = 0, w.weight[0] = 1.0f;
    return w;
  }
  const int c = cell_of(p);
  if (!tris_.empty()) {
    // Outside the grid, or in a cell no triangle overlaps: outside the hull (the grid covers it,
    // and every point of the hull lies in a triangle overlapping its cell).
    const uint32_t i0 = c < 0 ? 0 : cell_start_[size_t(c)], i1 = c < 0 ? 0 : cell_start_[size_t(c) + 1];
    if (i0 == i1) {
      w = hull_clamp(p, c);
      return w;
    }
    for (uint32_t i = i0; i < i1; ++i) {
      if (in_tri(cell_tris_[i], p, w)) return w;
    }
    // Inside the hull but missed by rounding: the triangle nearest to holding p.
    if (inside_hull(p, c)) {
      float best = -INFINITY;
      int best_t = -1;
      for (int t = 0; t < int(tris_.size()); ++t) {
        const Tri& d = tri_data_[size_t(t)];
        const Vec2 q = p - d.origin;
        const float b1 = d.m00 * q.x + d.m01 * q.y, b2 = d.m10 * q.x + d.m11 * q.y;
        const float m = std::min({1.0f - b1 - b2, b1, b2});
        if (m > best) best = m, best_t = t;
      }
      if (best > -1e-3f) {
        const Tri& d = tri_data_[size_t(best_t)];
        const Vec2 q = p - d.origin;
        float b[3] = {0, d.m00 * q.x + d.m01 * q.y, d.m10 * q.x + d.m11 * q.y};
        b[0] = 1.0f - b[1] - b[2];
        float sum = 0;
        for (float& v : b) sum += (v = std::max(v, 0.0f));
        w.count = 0;
        for (int i = 0; i < 3; ++i) {
          if (b[i] > 0)
            w.index[w.count] = tris_[size_t(best_t)][i], w.weight[w.count] = b[i] / sum, ++w.count;
        }
        return w;
      }
    }
  }
  w = hull_clamp(p, c);
  return w;
}

DirWeights HemisphereInterpolator::weights(const Vec3& dir) const {
  return weights_at(disc_point(dir));
}

}  // namespace pelt
