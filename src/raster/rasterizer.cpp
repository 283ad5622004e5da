#include <pelt/raster/rasterizer.h>

#include <cmath>

namespace pelt {
namespace {

// Screen coordinates are kept within +-2^20 pixels of the viewport so that fixed-point edge
// functions (28-bit coordinates, 57-bit products) never overflow.
constexpr float kGuard = float(1 << 20);

struct ClipVert {
  Vec4 c;
  Vec2 b;  // barycentrics (of vertices 1 and 2) in the original triangle
};

// Signed distance of a clip-space point to the plane `i` (inside >= 0).
float plane_distance(const Vec4& c, int i, float gx, float gy) {
  switch (i) {
    case 0:
      return c.z + c.w;  // near: z >= -w
    case 1:
      return c.w - c.z;  // far: z <= w
    case 2:
      return gx * c.w - c.x;  // guard band right
    case 3:
      return gx * c.w + c.x;  // guard band left
    case 4:
      return gy * c.w - c.y;  // guard band top
    default:
      return gy * c.w + c.y;  // guard band bottom
  }
}

float guard_x(const Camera& cam) {
  return kGuard / std::max(1.0f, float(cam.width));
}
float guard_y(const Camera& cam) {
  return kGuard / std::max(1.0f, float(cam.height));
}

// Inside all six planes (the unclipped path of setup_triangle, with w > 0).
bool inside_planes(const Vec4& c, float gx, float gy) {
  for (int p = 0; p < 6; ++p)
    if (plane_distance(c, p, gx, gy) < 0) return false;
  return c.w > 0;
}

}  // namespace

ScreenVertex project_vertex(const Camera& cam, const Vec4& c) {
  ScreenVertex v;
  v.inside = inside_planes(c, guard_x(cam), guard_y(cam));
  if (!v.inside) return v;
  const Vec3 s = cam.clip_to_screen(c);
  v.x = snap(s.x), v.y = snap(s.y), v.z = s.z, v.inv_w = 1.0f / c.w;
  return v;
}

namespace {
// Sutherland-Hodgman against the six planes, carrying the original barycentrics: for a triangle
// with a vertex outside them.
int setup_clipped(const Camera& cam, const Vec4& c0, const Vec4& c1, const Vec4& c2,
                  std::vector<ScreenTriangle>& out) {
  const float gx = guard_x(cam), gy = guard_y(cam);
  ClipVert buf_a[12], buf_b[12];
  int n = 3;
  buf_a[0] = {c0, Vec2(0, 0)}, buf_a[1] = {c1, Vec2(1, 0)}, buf_a[2] = {c2, Vec2(0, 1)};
  ClipVert* in = buf_a;
  ClipVert* outv = buf_b;
  for (int p = 0; p < 6 && n > 0; ++p) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClipVert& a = in[i];
      const ClipVert& b = in[(i + 1) % n];
      const float da = plane_distance(a.c, p, gx, gy), db = plane_distance(b.c, p, gx, gy);
      if (da >= 0) outv[m++] = a;
      if ((da >= 0) != (db >= 0)) {
        const float s = da / (da - db);
        outv[m++] = {a.c + s * (b.c - a.c), a.b + s * (b.b - a.b)};
      }
    }
    n = m;
    std::swap(in, outv);
  }
  if (n < 3) return 0;
  int added = 0;
  for (int k = 1; k + 1 < n; ++k) {
    const ClipVert* v[3] = {&in[0], &in[k], &in[k + 1]};
    Vec3 s[3];
    float iw[3];
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      ok &= v[i]->c.w > 0;
      s[i] = cam.clip_to_screen(v[i]->c), iw[i] = 1.0f / v[i]->c.w;
    }
    if (!ok) continue;
    ScreenTriangle t;
    t.clipped = true;
    for (int i = 0; i < 3; ++i) t.orig_b[i] = v[i]->b;
    if (!setup_unclipped(cam, s, iw, t)) continue;
    out.push_back(t);
    ++added;
  }
  return added;
}
}  // namespace

int setup_triangle(const Camera& cam, const Vec4 c[3], const ScreenVertex v[3],
                   std::vector<ScreenTriangle>& out) {
  if (!(v[0].inside && v[1].inside && v[2].inside)) return setup_clipped(cam, c[0], c[1], c[2], out);
  const int64_t x[3] = {v[0].x, v[1].x, v[2].x}, y[3] = {v[0].y, v[1].y, v[2].y};
  const float z[3] = {v[0].z, v[1].z, v[2].z}, iw[3] = {v[0].inv_w, v[1].inv_w, v[2].inv_w};
  ScreenTriangle t;
  if (!setup_fixed(cam.width, cam.height, x, y, z, iw, t)) return 0;
  out.push_back(t);
  return 1;
}

int setup_triangle(const Camera& cam, const Vec4& c0, const Vec4& c1, const Vec4& c2,
                   std::vector<ScreenTriangle>& out) {
  const Vec4 c[3] = {c0, c1, c2};
  const ScreenVertex v[3] = {project_vertex(cam, c0), project_vertex(cam, c1), project_vertex(cam, c2)};
  return setup_triangle(cam, c, v, out);
}

bool inside_guard_band(const Vec4& c0, const Vec4& c1, const Vec4& c2) {
  // A conservative fixed guard band of 64 viewports in NDC, independent of resolution.
  for (const Vec4* c : {&c0, &c1, &c2}) {
    if (!(c->w > 0) || c->z < -c->w || c->z > c->w) return false;
    if (std::abs(c->x) > 64.0f * c->w || std::abs(c->y) > 64.0f * c->w) return false;
  }
  return true;
}

bool setup_unclipped(const Camera& cam, const Vec3 s[3], const float inv_w[3], ScreenTriangle& t) {
  int64_t x[3], y[3];
  float z[3];
  for (int i = 0; i < 3; ++i) x[i] = snap(s[i].x), y[i] = snap(s[i].y), z[i] = s[i].z;
  return setup_fixed(cam.width, cam.height, x, y, z, inv_w, t);
}

bool setup_fixed(int width, int height, const int64_t x[3], const int64_t y[3], const float z[3],
                 const float inv_w[3], ScreenTriangle& t) {
  const int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
  if (area == 0) return false;
  // Screen y points down, so a triangle that is counter-clockwise in the usual (y up) sense has
  // negative area here.
  t.front_facing = area < 0;
  int order[3] = {0, 1, 2};
  if (area < 0) order[1] = 2, order[2] = 1;
  for (int i = 0; i < 3; ++i) {
    t.x[i] = x[order[i]], t.y[i] = y[order[i]];
    t.z[i] = z[order[i]], t.inv_w[i] = inv_w[order[i]];
  }
  if (area < 0) {
    if (t.clipped)
      std::swap(t.orig_b[1], t.orig_b[2]);
    else
      t.swapped = true;
  }
  const int64_t minx = std::min({x[0], x[1], x[2]}), maxx = std::max({x[0], x[1], x[2]});
  const int64_t miny = std::min({y[0], y[1], y[2]}), maxy = std::max({y[0], y[1], y[2]});
  // Pixels whose centre (i + 0.5) can lie inside: i in [ceil(min - 0.5), floor(max - 0.5)].
  auto lo = [](int64_t v) { return int((v - kSubpixel / 2 + kSubpixel - 1) >> kSubpixelBits); };
  auto hi = [](int64_t v) { return int(((v - kSubpixel / 2) >> kSubpixelBits) + 1); };
  t.bounds = {std::max(0, lo(minx)), std::max(0, lo(miny)), std::min(width, hi(maxx)),
              std::min(height, hi(maxy))};
  return !t.bounds.empty();
}

}  // namespace pelt
