#pragma once
// Triangle rasterization, small enough to read in one screen:
//
//   std::vector<ScreenTriangle> tris;
//   setup_triangle(camera, clip0, clip1, clip2, tris);       // clips, projects, snaps
//   for (auto& t : tris) rasterize(t, rect, [&](int x, int y, float z, float b1, float b2) {...});
//
// Rules: vertices snap to 1/256 pixel (sub-pixel precision); a pixel is covered when its centre is
// inside the triangle, and a centre exactly on an edge belongs to the triangle only when that edge
// is a top or left edge (the top-left fill rule), so triangles sharing an edge never both cover a
// pixel and never leave a gap. Depth is interpolated linearly in screen space (it is affine in
// screen space after the perspective divide); the barycentrics handed to the fragment function are
// perspective-correct and refer to the ORIGINAL triangle's vertices, even when near-plane clipping
// split it. Triangles are drawn regardless of their winding (micropolygons are two-sided); callers
// that cull use ScreenTriangle::front_facing.

#include <pelt/core/image.h>
#include <pelt/core/math.h>
#include <pelt/core/simd.h>
#include <pelt/raster/camera.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace pelt {

// Per-pixel depth in [0, 1], 1 channel, +infinity where nothing was drawn.
using DepthImage = Image;

inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixel = 1 << kSubpixelBits;

// An integer pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

// A triangle after clipping, projection and snapping, ready to rasterize in any tile.
struct ScreenTriangle {
  int64_t x[3], y[3];        // fixed point, kSubpixelBits fraction bits, vertices ordered so area > 0
  float z[3];                // depth in [0, 1]
  float inv_w[3];            // 1 / clip w, for perspective correction
  PixelRect bounds;          // covered pixels lie inside (clamped to the viewport)
  bool front_facing = true;  // counter-clockwise on screen as given (before reordering)
  // Barycentrics of this (sub)triangle's vertices with respect to the original triangle's
  // vertices 1 and 2 (vertex 0's weight is 1 - b1 - b2). Identity for unclipped triangles.
  Vec2 orig_b[3] = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
  bool clipped = false;
  bool swapped = false;  // unclipped, vertices 1 and 2 exchanged to make the area positive
};

// Clips the triangle (clip-space positions) against the near and far planes and a guard band,
// projects and snaps it, and appends the resulting screen triangles (0 when invisible or
// degenerate, up to 7 when clipped). Returns how many were appended.
int setup_triangle(const Camera& cam, const Vec4& c0, const Vec4& c1, const Vec4& c2,
                   std::vector<ScreenTriangle>& out);

// A vertex projected once for all the triangles that share it: `inside` when its clip-space position
// is inside the near/far planes and the guard band (with w > 0), and then its snapped screen position,
// depth and 1 / w, as setup_triangle computes them.
struct ScreenVertex {
  int64_t x = 0, y = 0;
  float z = 0, inv_w = 0;
  bool inside = false;
};
ScreenVertex project_vertex(const Camera& cam, const Vec4& clip);
// setup_triangle() for a triangle whose vertices were projected (c: their clip-space positions, for
// the clipping path), with the same result.
int setup_triangle(const Camera& cam, const Vec4 c[3], const ScreenVertex v[3],
                   std::vector<ScreenTriangle>& out);

// Sets up a triangle known to be inside the near/far planes and the guard band (no clipping):
// the fast path. Returns false when degenerate or outside the viewport.
bool setup_unclipped(const Camera& cam, const Vec3 screen[3], const float inv_w[3], ScreenTriangle& out);

// Sets up a triangle from already snapped fixed-point coordinates (kSubpixelBits fraction bits).
bool setup_fixed(int width, int height, const int64_t x[3], const int64_t y[3], const float z[3],
                 const float inv_w[3], ScreenTriangle& out);

// Snaps a screen coordinate (pixels) to fixed point, to the nearest (ties to even: nearbyint
// compiles to one instruction, where llround was a library call per vertex).
inline int64_t snap(float v) {
  return int64_t(std::nearbyint(double(v) * kSubpixel));
}

// True when all three clip-space points are inside the near/far planes and the guard band.
bool inside_guard_band(const Vec4& c0, const Vec4& c1, const Vec4& c2);

// Integer division rounding toward minus infinity (d > 0).
inline int64_t floor_div(int64_t n, int64_t d) {
  return n >= 0 ? n / d : -((-n + d - 1) / d);
}

// Narrows the span [lo, hi) of pixels xa + i (lo >= xa, hi <= xb) to those where the edge
// function e + S i is >= 0 (e: its value at pixel xa, S: its step per pixel), exactly, by integer
// division: how rasterize_screen and QuadRaster walk a row without testing each pixel.
inline void clip_span(int64_t e, int64_t S, int xa, int xb, int& lo, int& hi) {
  if (S > 0) {
    if (e < 0) lo = int(std::clamp<int64_t>(int64_t(xa) - floor_div(e, S), lo, xb));
  } else if (S < 0) {
    hi = int(std::clamp<int64_t>(int64_t(xa) + floor_div(e, -S) + 1, xa, hi));
  } else if (e < 0) {
    hi = lo;
  }
}

// The perspective-correct barycentrics (with respect to the original triangle's vertices 1 and
// 2) of the point with screen-space weights (l1, l2) of `t`'s vertices 1 and 2.
inline void perspective_barycentrics(const ScreenTriangle& t, float l1, float l2, float& b1, float& b2) {
  const float l0 = 1.0f - l1 - l2;
  const float p0 = l0 * t.inv_w[0], p1 = l1 * t.inv_w[1], p2 = l2 * t.inv_w[2];
  const float s = 1.0f / (p0 + p1 + p2);
  b1 = p1 * s, b2 = p2 * s;
  if (t.swapped) std::swap(b1, b2);
  if (t.clipped) {
    const float b0 = 1.0f - b1 - b2;
    const Vec2 o = b0 * t.orig_b[0] + b1 * t.orig_b[1] + b2 * t.orig_b[2];
    b1 = o.x, b2 = o.y;
  }
}

// The edge functions of a screen triangle over its pixels inside a rectangle, set up for walking
// rows: E_i (edge i is opposite vertex i, from vertex i+1 to vertex i+2) at the centre of pixel
// (xa, ya + k) is row[i] after k calls of next_row(), and grows by stepx[i] per pixel in x.
// Positive inside; top-left edges keep E == 0.
struct ScreenEdges {
  int xa, xb, ya, yb;
  int64_t row[3], stepx[3], stepy[3];
  float inv_area;
  // False when the triangle has no pixel in `rect`.
  bool setup(const ScreenTriangle& t, const PixelRect& rect) {
    xa = std::max(t.bounds.x0, rect.x0), xb = std::min(t.bounds.x1, rect.x1);
    ya = std::max(t.bounds.y0, rect.y0), yb = std::min(t.bounds.y1, rect.y1);
    if (xa >= xb || ya >= yb) return false;
    const int64_t px0 = int64_t(xa) * kSubpixel + kSubpixel / 2,
                  py0 = int64_t(ya) * kSubpixel + kSubpixel / 2;
    for (int i = 0; i < 3; ++i) {
      const int a = (i + 1) % 3, b = (i + 2) % 3;
      const int64_t dx = t.x[b] - t.x[a], dy = t.y[b] - t.y[a];
      // E(p) = dx * (py - ya) - dy * (px - xa): A = -dy, B = dx.
      const bool top_left = dy < 0 || (dy == 0 && dx > 0);
      const int64_t C = dy * t.x[a] - dx * t.y[a] - (top_left ? 0 : 1);
      row[i] = -dy * px0 + dx * py0 + C;
      stepx[i] = -dy * kSubpixel, stepy[i] = dx * kSubpixel;
    }
    const int64_t area = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.y[1] - t.y[0]) * (t.x[2] - t.x[0]);
    inv_area = 1.0f / float(area);
    return true;
  }
  // The current row's covered pixels [lo, hi) as one span (see QuadRaster::spans).
  void span(int& lo, int& hi) const {
    lo = xa, hi = xb;
    for (int i = 0; i < 3 && lo < hi; ++i) clip_span(row[i], stepx[i], xa, xb, lo, hi);
  }
  void next_row() { row[0] += stepy[0], row[1] += stepy[1], row[2] += stepy[2]; }
};

// Calls frag(x, y, z, l1, l2) for every covered pixel of `t` inside `rect`, in scanline order (each
// row's pixels found as one span from the edge functions, not tested one by one), with
// the screen-space weights of vertices 1 and 2 (perspective_barycentrics() turns them into the
// original triangle's barycentrics): for passes that keep only the nearest fragment and need the
// barycentrics of that one alone (a visibility buffer).
template <class Frag>
inline void rasterize_screen(const ScreenTriangle& t, const PixelRect& rect, Frag&& frag) {
  ScreenEdges E;
  if (!E.setup(t, rect)) return;
  for (int y = E.ya; y < E.yb; ++y, E.next_row()) {
    int lo, hi;
    E.span(lo, hi);
    int64_t e1 = E.row[1] + E.stepx[1] * (lo - E.xa), e2 = E.row[2] + E.stepx[2] * (lo - E.xa);
    for (int x = lo; x < hi; ++x) {
      // Undo the fill-rule bias for the weights: it is at most 1 in 2^16 of a pixel's area.
      const float l1 = float(e1) * E.inv_area, l2 = float(e2) * E.inv_area, l0 = 1.0f - l1 - l2;
      frag(x, y, l0 * t.z[0] + l1 * t.z[1] + l2 * t.z[2], l1, l2);
      e1 += E.stepx[1], e2 += E.stepx[2];
    }
  }
}

// rasterize_screen() four pixels at a time: frag4(x, y, mask, z, l1, l2) for pixels x .. x + 3 of
// row y in vector lanes, those whose lane is set in `mask` (-1) being covered (the other lanes are
// to be ignored), with rasterize_screen()'s values bit for bit, rows in order and each row's
// pixels left to right. A narrow triangle (the common one on a finely tessellated mesh: a few
// pixels per row) is tested per pixel in the lanes of its rectangle's groups, with 32-bit edge
// functions (exact when they stay below 2^31 in magnitude over the rectangle, checked once at its
// corners since they are affine), which is cheaper than finding each row's span by division. A
// wider one walks the spans, its edge functions stepped in double lanes (exact below 2^53, which
// any triangle near the viewport is), or converted lane by lane from the exact integers.
template <class Frag4>
inline void rasterize_screen4(const ScreenTriangle& t, const PixelRect& rect, Frag4&& frag4) {
  ScreenEdges E;
  if (!E.setup(t, rect)) return;
  // The largest |E| over the rectangle and beyond it, to the last group's spare lanes and the step past it.
  int64_t emax = 0;
  const int64_t w = E.xb + 7 - E.xa, h = E.yb - 1 - E.ya;
  for (int i = 0; i < 3; ++i)
    for (const int64_t X : {int64_t(0), w})
      for (const int64_t Y : {int64_t(0), h}) {
        const int64_t e = E.row[i] + E.stepx[i] * X + E.stepy[i] * Y;
        emax = std::max(emax, e < 0 ? -e : e);
      }
  // The fragments of the group at x, given its edge values of vertices 1 and 2 as floats.
  auto group = [&](int x, int y, I4 mask, F4 f1, F4 f2) {
    const F4 l1 = f1 * E.inv_area, l2 = f2 * E.inv_area, l0 = 1.0f - l1 - l2;
    frag4(x, y, mask, l0 * t.z[0] + l1 * t.z[1] + l2 * t.z[2], l1, l2);
  };
  if (E.xb - E.xa <= 12 && emax < (int64_t(1) << 31)) {
    I4 step[3];
    for (int i = 0; i < 3; ++i) step[i] = I4{} + int32_t(E.stepx[i]);
    for (int y = E.ya; y < E.yb; ++y, E.next_row()) {
      I4 e[3];
      for (int i = 0; i < 3; ++i) e[i] = int32_t(E.row[i]) + kLanes * step[i];
      for (int x = E.xa; x < E.xb; x += 4) {
        const I4 in = ((e[0] | e[1] | e[2]) >= 0) & (kLanes < E.xb - x);
        if (lane_bits(in) != 0)
          group(x, y, in, __builtin_convertvector(e[1], F4), __builtin_convertvector(e[2], F4));
        for (int i = 0; i < 3; ++i) e[i] += 4 * step[i];
      }
    }
    return;
  }
  const bool exact = emax < (int64_t(1) << 53);
  const D4 lane = {0, 1, 2, 3};
  const D4 s1 = lane * double(E.stepx[1]), s2 = lane * double(E.stepx[2]);
  for (int y = E.ya; y < E.yb; ++y, E.next_row()) {
    int lo, hi;
    E.span(lo, hi);
    for (int x = lo; x < hi; x += 4) {
      const int64_t e1 = E.row[1] + E.stepx[1] * (x - E.xa), e2 = E.row[2] + E.stepx[2] * (x - E.xa);
      F4 f1, f2;
      if (exact) {
        f1 = __builtin_convertvector(double(e1) + s1, F4), f2 = __builtin_convertvector(double(e2) + s2, F4);
      } else {
        for (int k = 0; k < 4; ++k) f1[k] = float(e1 + E.stepx[1] * k), f2[k] = float(e2 + E.stepx[2] * k);
      }
      group(x, y, kLanes < hi - x, f1, f2);
    }
  }
}

// Calls frag(x, y, z, b1, b2) for every covered pixel of `t` inside `rect`, in scanline order.
template <class Frag>
inline void rasterize(const ScreenTriangle& t, const PixelRect& rect, Frag&& frag) {
  rasterize_screen(t, rect, [&](int x, int y, float z, float l1, float l2) {
    float b1, b2;
    perspective_barycentrics(t, l1, l2, b1, b2);
    frag(x, y, z, b1, b2);
  });
}

// A planar quad whose corners (fixed point, kSubpixelBits) project to a convex polygon, with
// texture coordinates (0,0), (1,0), (1,1), (0,1) at corners 0..3, set up for rasterization: four
// edge functions (the same top-left fill rule as triangles) and the plane equations of z, 1/w,
// u/w and v/w, which hold over the whole quad because it is planar. One quad is half the set-up
// and coverage work of two triangles.
//
// Coverage is walked as exact spans: for each pixel row the first and last covered pixel follow
// from the four edge functions by integer division, so the inner loop over a span has no edge
// test and no mispredicted branch at the quad's border. Attributes are evaluated from absolute
// pixel positions (not accumulated), so the result does not depend on where a tile starts:
// identical images for any tile size and thread count.
struct QuadRaster {
  int64_t A[4], B[4], C[4];  // E_k(X, Y) = A X + B Y + C >= 0 inside (X, Y fixed point)
  PixelRect bounds;
  double x0, y0;          // corner 0 in pixels
  double zy, qy, uy, vy;  // d/dy of z, 1/w, u/w, v/w (per pixel)
  float zx, qx, ux, vx;   // d/dx
  float z0, q0;           // z and 1/w at corner 0

  // The attributes of one row, at pixel centre offset cx = px + 0.5 - x0 from corner 0.
  struct Row {
    float z0, q0, u0, v0;
  };
  Row row(int py) const {
    const double cy = py + 0.5 - y0;
    return {float(double(z0) + zy * cy), float(double(q0) + qy * cy), float(uy * cy), float(vy * cy)};
  }
  float cx(int px) const { return float(px + 0.5 - x0); }
  // cx() of pixels px .. px + 3, bit for bit.
  F4 cx4(int px) const {
    const D4 p = {double(px), double(px) + 1, double(px) + 2, double(px) + 3};
    return __builtin_convertvector(p + 0.5 - x0, F4);
  }
  // cx4() of the groups of pixels px, px + 4, px + 8, ... in turn, bit for bit: the pixel
  // centres (exact in double) advance by one addition a group.
  struct Cx4Run {
    D4 centre;  // px + 0.5 .. px + 3.5
    double x0;
    F4 next() {
      const F4 c = __builtin_convertvector(centre - x0, F4);
      centre += 4.0;
      return c;
    }
  };
  Cx4Run cx4_run(int px) const {
    return {D4{double(px), double(px) + 1, double(px) + 2, double(px) + 3} + 0.5, x0};
  }
  // The same in fixed point, where `fixed_cx` (every pixel of the bounds, and a group's lanes past
  // them, in 32 bits): cx = N / kSubpixel with N = (px + 0.5 - x0) kSubpixel an integer, and
  // rounding N to float then scaling by a power of two rounds as rounding N / kSubpixel (exact in
  // double) does, so the floats are cx4()'s bit for bit.
  struct Cx4RunFixed {
    I4 n;  // N of the group's four pixels
    F4 next() {
      const F4 c = __builtin_convertvector(n, F4) * (1.0f / float(kSubpixel));
      n += 4 * kSubpixel;
      return c;
    }
  };
  Cx4RunFixed cx4_run_fixed(int px) const {
    const int32_t n = int32_t(int64_t(px) * kSubpixel + kSubpixel / 2 - x0_fixed);
    return {I4{n, n + kSubpixel, n + 2 * kSubpixel, n + 3 * kSubpixel}};
  }
  int32_t x0_fixed;  // corner 0's x (fixed point)
  bool fixed_cx;     // cx4_run_fixed() holds over the bounds

  // Sets up the quad; false when the corners are not a proper convex quad (the caller then
  // draws two triangles).
  bool setup(const int32_t cx_fixed[4], const int32_t cy_fixed[4], const float qz[4], const float qw[4],
             const PixelRect& box) {
    int64_t x[4], y[4];
    for (int k = 0; k < 4; ++k) x[k] = cx_fixed[k], y[k] = cy_fixed[k];
    // Orientation from the corner cross products; all must agree (strictly) for a convex quad.
    int sign = 0;
    for (int k = 0; k < 4; ++k) {
      const int a = k, b = (k + 1) & 3, c = (k + 2) & 3;
      const int64_t cr = (x[b] - x[a]) * (y[c] - y[a]) - (y[b] - y[a]) * (x[c] - x[a]);
      const int s = cr > 0 ? 1 : cr < 0 ? -1 : 0;
      if (s == 0 || (sign != 0 && s != sign)) return false;
      sign = s;
    }
    bounds = box;
    // Edges k -> k+1 (or reversed for negative orientation), E > 0 inside, top-left keeps E == 0.
    for (int k = 0; k < 4; ++k) {
      int a = k, b = (k + 1) & 3;
      if (sign < 0) std::swap(a, b);
      const int64_t dx = x[b] - x[a], dy = y[b] - y[a];
      A[k] = -dy;
      B[k] = dx;
      const bool top_left = dy < 0 || (dy == 0 && dx > 0);
      C[k] = dy * x[a] - dx * y[a] - (top_left ? 0 : 1);
    }
    // Plane equations f(px, py) = f0 + fx (px - x0) + fy (py - y0) from corners 0, 1, 2 (pixels).
    const double s = 1.0 / kSubpixel;
    x0 = x[0] * s, y0 = y[0] * s;
    x0_fixed = cx_fixed[0];
    // N over the bounds' pixels and the lanes (and one step) past them.
    const int64_t n_lo = int64_t(box.x0) * kSubpixel + kSubpixel / 2 - x[0],
                  n_hi = (int64_t(box.x1) + 8) * kSubpixel + kSubpixel / 2 - x[0];
    fixed_cx = n_lo >= std::numeric_limits<int32_t>::min() && n_hi <= std::numeric_limits<int32_t>::max();
    const double e1x = (x[1] - x[0]) * s, e1y = (y[1] - y[0]) * s;
    const double e2x = (x[2] - x[0]) * s, e2y = (y[2] - y[0]) * s;
    const double det = e1x * e2y - e2x * e1y;
    auto plane = [&](double f0, double f1, double f2, double& fx, double& fy) {
      const double d1 = f1 - f0, d2 = f2 - f0;
      fx = (d1 * e2y - d2 * e1y) / det;
      fy = (e1x * d2 - e2x * d1) / det;
    };
    double dzx, dqx, dux, dvx;
    plane(qz[0], qz[1], qz[2], dzx, zy);
    plane(qw[0], qw[1], qw[2], dqx, qy);
    plane(0.0, qw[1], qw[2], dux, uy);  // u/w: u = 0, 1, 1 at corners 0, 1, 2
    plane(0.0, 0.0, qw[2], dvx, vy);    // v/w: v = 0, 0, 1
    zx = float(dzx), qx = float(dqx), ux = float(dux), vx = float(dvx);
    z0 = qz[0], q0 = qw[0];
    return true;
  }

  // Calls span(py, xa, xb) for every row of `rect` the quad covers, with [xa, xb) its covered
  // pixels, top to bottom.
  template <class Span>
  PELT_INLINE void spans(const PixelRect& rect, Span&& span) const {
    const int xa = std::max(bounds.x0, rect.x0), xb = std::min(bounds.x1, rect.x1);
    const int ya = std::max(bounds.y0, rect.y0), yb = std::min(bounds.y1, rect.y1);
    if (xa >= xb || ya >= yb) return;
    const int64_t px0 = int64_t(xa) * kSubpixel + kSubpixel / 2;
    for (int py = ya; py < yb; ++py) {
      const int64_t Y = int64_t(py) * kSubpixel + kSubpixel / 2;
      int lo = xa, hi = xb;
      for (int k = 0; k < 4 && lo < hi; ++k)
        clip_span(A[k] * px0 + B[k] * Y + C[k], A[k] * kSubpixel, xa, xb, lo, hi);
      if (lo < hi) span(py, lo, hi);
    }
  }
};

// Rasterizes a planar convex quad (see QuadRaster), calling frag(x, y, z, u, v) with
// perspective-correct (u, v) for every covered pixel inside `rect`, in scanline order. Returns
// false, drawing nothing, when the corners are not a proper convex quad.
template <class Frag>
inline bool rasterize_quad(const int32_t qx[4], const int32_t qy[4], const float qz[4], const float qw[4],
                           const PixelRect& bounds, const PixelRect& rect, Frag&& frag) {
  QuadRaster q;
  if (!q.setup(qx, qy, qz, qw, bounds)) return false;
  q.spans(rect, [&](int py, int xa, int xb) {
    const QuadRaster::Row r = q.row(py);
    for (int px = xa; px < xb; ++px) {
      const float cx = q.cx(px);
      const float iq = 1.0f / (r.q0 + q.qx * cx);
      frag(px, py, r.z0 + q.zx * cx, (r.u0 + q.ux * cx) * iq, (r.v0 + q.vx * cx) * iq);
    }
  });
  return true;
}

}  // namespace pelt
