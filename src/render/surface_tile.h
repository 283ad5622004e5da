#pragma once
// The surface pass's per-tile stages (private to the render module): the visibility buffer of a
// tile (the nearest fragment per pixel) and SurfaceTileShading, which shades a tile from it at a
// shading rate of 1, 2, 4 or 8 (surface_pass.h says what each rate computes).

#include <pelt/core/error.h>
#include <pelt/core/simd.h>
#include <pelt/raster/mesh_raster.h>
#include <pelt/render/surface_pass.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <thread>
#include <vector>

namespace pelt::surface_detail {

// One pixel of the visibility buffer: the nearest fragment's screen triangle (an index into
// MeshRasterScratch::tris; ~0u where nothing was drawn) and its screen-space weights.
struct Hit {
  uint32_t tri;
  float l1, l2;
};

// The visibility buffer, per pixel of a tile's drawn rectangle `dr`: the nearest fragment's
// depth, triangle and weights, in separate arrays (the depth test runs four pixels at a time).
// The mesh face and perspective-correct barycentrics are derived only where a hit is read: most
// pixels of a lattice cell are only checked for their face, never shaded. The arrays are the
// calling thread's own, reused from tile to tile.
class Visibility {
 public:
  explicit Visibility(const PixelRect& dr)
      : dr_(dr), dw_(dr.x1 - dr.x0), n_(size_t(dr.x1 - dr.x0) * size_t(dr.y1 - dr.y0)) {
    // Three spare entries: a group's lanes past the last pixel (loaded and stored back unchanged).
    hz().assign(n_ + 3, std::numeric_limits<float>::infinity()), htri().assign(n_ + 3, -1),
        hl1().resize(n_ + 3), hl2().resize(n_ + 3);
    z_ = hz().data(), tri_ = htri().data(), l1_ = hl1().data(), l2_ = hl2().data();
  }

  // Draws the tile's fragments (for_each_mesh_tile's `fragments`): the nearest per pixel; ties go
  // to the lower triangle (face order), so the result is order-free (and a pixel of the apron is
  // what its own tile finds). Returns whether any pixel was drawn.
  template <class Fragments>
  bool draw(Fragments&& fragments) {
    float* const zb = z_;
    int32_t* const tb = tri_;
    float *const l1b = l1_, *const l2b = l2_;
    const PixelRect dr = dr_;
    const int dw = dw_;
    const size_t n = n_;
    float far = -1.0f;  // the farthest depth once the front faces are in
    I4 drew = {0, 0, 0, 0};
    fragments(
        [&](uint32_t ti, int x, int y, I4 mask, F4 z, F4 l1, F4 l2) {
          const size_t i = size_t(y - dr.y0) * dw + size_t(x - dr.x0);
          const F4 cz = load4(zb + i);
          const I4 ct = load4(tb + i), t4 = I4{0, 0, 0, 0} + int32_t(ti);
          // An empty pixel's depth is +inf, so its triangle (-1) never decides.
          const I4 m = ((z < cz) | ((z == cz) & (t4 < ct))) & mask;
          store4(zb + i, m ? z : cz);
          store4(tb + i, m ? t4 : ct);
          store4(l1b + i, m ? l1 : load4(l1b + i));
          store4(l2b + i, m ? l2 : load4(l2b + i));
          drew |= m;
        },
        [&](const ScreenTriangle& t) {
          if (far < 0) far = tile_far_depth(zb, n);
          return nearest_depth(t) > far;
        });
    return lane_bits(drew) != 0;
  }

  Hit hit(int x, int y) const {
    const size_t i = size_t(y - dr_.y0) * dw_ + size_t(x - dr_.x0);
    return Hit{uint32_t(tri_[i]), l1_[i], l2_[i]};
  }
  // Row y's depths from column x0 on.
  const float* depth_row(int x0, int y) const { return z_ + size_t(y - dr_.y0) * dw_ + size_t(x0 - dr_.x0); }

 private:
  static std::vector<float>& hz() {
    thread_local std::vector<float> v;
    return v;
  }
  static std::vector<float>& hl1() {
    thread_local std::vector<float> v;
    return v;
  }
  static std::vector<float>& hl2() {
    thread_local std::vector<float> v;
    return v;
  }
  static std::vector<int32_t>& htri() {  // ~0u is -1: triangle indices stay below 2^31
    thread_local std::vector<int32_t> v;
    return v;
  }
  PixelRect dr_;
  int dw_;
  size_t n_;
  float *z_, *l1_, *l2_;
  int32_t* tri_;
};

// A lattice point (rates 4 and 8: the pixels whose x and y are multiples of 4): its hit resolved
// and shaded.
struct Corner {
  bool shaded = false;  // false: background
  uint32_t face = ~0u;
  ShadePoint sp;
  Vec3 v;  // the view vector at sp.p (Camera::view_vector)
  Vec3 col;
  uint32_t shadow = 0;  // SurfaceShader::shade_tracked's state
};

// The frame's lattice points, each shaded at most once per frame, on demand: a point on a tile's
// right or bottom border is also a corner of the tiles beside it (drawn in their aprons), and
// whichever tile needs it first shades it while the others read the result (or wait the moment it
// takes, when two need it at once). A point's shading does not depend on the tile that computes
// it (a pixel of the apron is what its own tile finds), so the image does not either.
class FrameLattice {
 public:
  // Every point of a width x height image not looked at yet.
  void start(int width, int height) {
    w_ = (width + 3) / 4;
    const size_t n = size_t(w_) * size_t((height + 3) / 4);
    if (points_.size() < n) points_.resize(n);
    state_.assign(n, kFree);
  }
  // The point at pixel (4 i, 4 j).
  size_t index(int i, int j) const { return size_t(j) * size_t(w_) + size_t(i); }
  Corner& point(size_t k) { return points_[k]; }
  // Whether the caller is to shade point k now (then publish() it); false once it is shaded
  // (waiting while another tile shades it).
  bool claim(size_t k) {
    std::atomic_ref<int8_t> s(state_[k]);
    int8_t v = s.load(std::memory_order_acquire);
    if (v == kDone) return false;
    if (v == kFree && s.compare_exchange_strong(v, kBusy, std::memory_order_acquire)) return true;
    while (s.load(std::memory_order_acquire) != kDone) std::this_thread::yield();
    return false;
  }
  void publish(size_t k) { std::atomic_ref<int8_t>(state_[k]).store(kDone, std::memory_order_release); }
  // Whether point k is shaded (and its Corner then final).
  bool shaded(size_t k) {
    return std::atomic_ref<int8_t>(state_[k]).load(std::memory_order_acquire) == kDone;
  }

 private:
  static constexpr int8_t kFree = 0, kBusy = 1, kDone = 2;
  int w_ = 0;
  std::vector<Corner> points_;  // kept from frame to frame: only the states are reset
  std::vector<int8_t> state_;
};

// Shades tile `r` (drawn rectangle `dr`) into `color` from its visibility buffer, at a rate.
// A block of pixels seeing several triangles is still one smooth piece of surface when its
// corner points lie within a few pixels' footprint of each other and their normals and texture
// coordinates agree (smooth()): it is then shaded from its corners (with ~60-pixel triangles, as
// on the bunny at 1024 x 1024, most blocks straddle a triangle edge). Silhouettes, creases, depth
// steps, uv seams and grazing views fail the test and are shaded finer.
class SurfaceTileShading {
 public:
  static constexpr float kMinNormalDot = 0.98f;  // about 11 degrees
  static constexpr float kMaxUvSpread = 1.0f / 64.0f;
  // Near silhouettes the BTF changes fastest, with the view's elevation, which the normal test
  // alone lets vary from ~80 to 90 degrees: the cosine of the view to the normal must also agree.
  static constexpr float kMaxViewCosSpread = 0.05f;
  // Lattice cells whose view cosines disagree are kept when their interpolation predicts the
  // exact shading at the centre within 0.005 of the radiance (of 1 below 1, the usual range),
  // about an 8-bit step.
  static constexpr float kMaxCentreError = 0.005f;

  SurfaceTileShading(const Camera& cam, const SurfaceGeometry& g, const SurfaceShader& shader,
                     const MeshRasterScratch& scratch, const Visibility& vis, const PixelRect& r,
                     const PixelRect& dr, Image& color, FrameLattice* lattice = nullptr)
      : cam_(cam),
        g_(g),
        shader_(shader),
        scratch_(scratch),
        vis_(vis),
        r_(r),
        dr_(dr),
        color_(color),
        pixel_size_(cam.pixel_size_at(1.0f)),
        lattice_(lattice),
        li0_(r.x0 / 4),
        lj0_(r.y0 / 4) {}

  // The whole tile at shading rate `step` (1, 2, 4 or 8; 4 and 8 need the frame's lattice).
  void shade(int step) {
    if (step == 1) {
      per_pixel(r_.x0, r_.y0, r_.x1, r_.y1);
      return;
    }
    if (step == 2) {
      for (int y = r_.y0; y < r_.y1; y += 2)
        for (int x = r_.x0; x < r_.x1; x += 2) block2(x, y);
      return;
    }
    PELT_CHECK(lattice_ != nullptr) << "shading rate " << step << " needs the frame's lattice";
    for (int y = r_.y0; y < r_.y1; y += step)
      for (int x = r_.x0; x < r_.x1; x += step) {
        if (step == 8 && cell(x, y, 8)) continue;
        for (int yy = y; yy < std::min(y + step, r_.y1); yy += 4)
          for (int xx = x; xx < std::min(x + step, r_.x1); xx += 4) cell4(xx, yy);
      }
  }

  // Every pixel of [x0, x1) x [y0, y1) shaded on its own (background: 0).
  void per_pixel(int x0, int y0, int x1, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const Hit h = vis_.hit(x, y);
        if (h.tri != ~0u) {
          const Resolved o = resolve(h);
          put(x, y, shade_at(o.face, o.b1, o.b2));
        } else {
          float* o = color_.pixel(x, y);
          o[0] = o[1] = o[2] = o[3] = 0.0f;
        }
      }
  }

  // Rate 2: the 2x2 block at (x, y). Seeing one triangle, it is shaded once at its mean
  // barycentrics; seeing several, once at the mean of its four points when they are one smooth
  // piece of surface (shade_block); else per pixel.
  void block2(int x, int y) {
    if (x + 1 < r_.x1 && y + 1 < r_.y1) {
      const Hit a = vis_.hit(x, y), b = vis_.hit(x + 1, y), c = vis_.hit(x, y + 1),
                d = vis_.hit(x + 1, y + 1);
      if ((a.tri & b.tri & c.tri & d.tri) == ~0u) {  // background
        std::fill_n(color_.pixel(x, y), 8, 0.0f);
        std::fill_n(color_.pixel(x, y + 1), 8, 0.0f);
        return;
      }
      const uint32_t fa = face_of(a);
      if (fa != ~0u && fa == face_of(b) && fa == face_of(c) && fa == face_of(d)) {
        const Resolved ra = resolve(a), rb = resolve(b), rc = resolve(c), rd = resolve(d);
        const Vec3 col =
            shade_at(fa, 0.25f * (ra.b1 + rb.b1 + rc.b1 + rd.b1), 0.25f * (ra.b2 + rb.b2 + rc.b2 + rd.b2));
        put4(x, y, col);
        return;
      }
      if (a.tri != ~0u && b.tri != ~0u && c.tri != ~0u && d.tri != ~0u) {
        const Hit* const four[4] = {&a, &b, &c, &d};
        ShadePoint sp[4];
        Vec3 v[4], col;
        if (shade_block(four, sp, v, col)) {
          put4(x, y, col);
        } else {  // per pixel, at the points shade_block found (what shade_at computes)
          put(x, y, shader_.shade(sp[0], v[0])), put(x + 1, y, shader_.shade(sp[1], v[1]));
          put(x, y + 1, shader_.shade(sp[2], v[2])), put(x + 1, y + 1, shader_.shade(sp[3], v[3]));
        }
        return;
      }
    }
    per_pixel(x, y, std::min(x + 2, r_.x1), std::min(y + 2, r_.y1));
  }

  // Rate 4: the 4x4 cell at (x, y) interpolated (cell()), or split into 2x2 blocks.
  void cell4(int x, int y) {
    if (cell(x, y, 4)) return;
    for (int yy = y; yy < std::min(y + 4, r_.y1); yy += 2)
      for (int xx = x; xx < std::min(x + 4, r_.x1); xx += 2) block2(xx, yy);
  }

  // Rates 4 and 8: the BTF evaluated exactly at the pixels of a 4- (8-) pixel lattice and
  // interpolated bilinearly over each cell whose corners are one smooth piece of surface (the
  // test above) and whose pixels all see it: each on a corner's triangle, or within a pixel's
  // footprint of the point the corners interpolate to (no occluder, hole or step inside). Where
  // only the view cosines disagree (the view's elevation changing across the cell, near
  // silhouettes), the cell is kept when its interpolation predicts the exact shading at its
  // centre. Returns false (nothing written) for a cell that must split (8 into 4, 4 into 2x2
  // blocks). The lattice points cells share are shaded once, on demand (FrameLattice).
  bool cell(int x, int y, int size) {
    // The cell's far corners must exist: inside the drawn rectangle (not past the image).
    if (x + size >= dr_.x1 || y + size >= dr_.y1 || x + size > r_.x1 || y + size > r_.y1) return false;
    const int i = (x - r_.x0) / 4, j = (y - r_.y0) / 4, d = size / 4;
    const Corner* c[4] = {&corner(i, j), &corner(i + d, j), &corner(i, j + d), &corner(i + d, j + d)};
    ShadePoint sp[4];
    Vec3 v[4];
    for (int k = 0; k < 4; ++k) {
      // A shadow's edge (a penumbra at a corner, or corners lit by different lights) is not
      // interpolated across.
      if (!c[k]->shaded || c[k]->shadow != c[0]->shadow || (c[k]->shadow >> 16) != 0) return false;
      sp[k] = c[k]->sp, v[k] = c[k]->v;
    }
    ShadePoint m;
    Vec3 mv;
    bool view_cos_ok;
    if (!smooth(sp, v, size, m, mv, view_cos_ok)) return false;
    if (!cell_sees_corners(x, y, size, c, sp, footprint(m.p))) return false;
    if (!view_cos_ok && !centre_predicted(x, y, size, i, j, c)) return false;
    const float inv = 1.0f / float(size);
    for (int yy = 0; yy < size; ++yy) {
      const float fy = inv * float(yy);
      const Vec3 left = (1 - fy) * c[0]->col + fy * c[2]->col, right = (1 - fy) * c[1]->col + fy * c[3]->col;
      for (int xx = 0; xx < size; ++xx) put(x + xx, y + yy, left + (inv * float(xx)) * (right - left));
    }
    return true;
  }

 private:
  struct Resolved {
    uint32_t face;
    float b1, b2;
  };
  // A hit's mesh face (~0u where nothing was drawn), and its face and barycentrics.
  uint32_t face_of(const Hit& h) const { return h.tri == ~0u ? ~0u : scratch_.face[h.tri]; }
  Resolved resolve(const Hit& h) const {
    Resolved o;
    o.face = scratch_.face[h.tri];
    perspective_barycentrics(scratch_.tris[h.tri], h.l1, h.l2, o.b1, o.b2);
    return o;
  }
  // The shading inputs at a hit, the normal turned toward the eye where the triangle itself is
  // seen from behind (a back face seen through a hole is shaded as seen). Whether it is: its
  // geometric normal, taken on the eye's side, against the interpolated normal (so the test does
  // not depend on the winding). At a silhouette of a closed mesh the interpolated normal often
  // faces a little away while the triangle faces the eye: it is kept (the BTF clamps the view to
  // the horizon), where turning it over put every light below the horizon, a black rim.
  ShadePoint point_at(uint32_t face, float b1, float b2, Vec3& v) const {
    ShadePoint sp = interpolate(g_, face, b1, b2);
    v = cam_.view_vector(sp.p);
    if (glm::dot(sp.n, v) < 0) {
      const glm::uvec3 t = g_.triangles[face];
      Vec3 ng = glm::cross(g_.positions[t.y] - g_.positions[t.x], g_.positions[t.z] - g_.positions[t.x]);
      if (glm::dot(ng, v) < 0) ng = -ng;
      if (glm::dot(ng, sp.n) < 0) sp.n = -sp.n;
    }
    return sp;
  }
  Vec3 shade_at(uint32_t face, float b1, float b2) const {
    Vec3 v;
    const ShadePoint sp = point_at(face, b1, b2, v);
    return shader_.shade(sp, v);
  }
  void put(int x, int y, const Vec3& c) {
    float* o = color_.pixel(x, y);
    o[0] = c.x, o[1] = c.y, o[2] = c.z, o[3] = 1.0f;
  }
  void put4(int x, int y, const Vec3& c) {
    put(x, y, c), put(x + 1, y, c), put(x, y + 1, c), put(x + 1, y + 1, c);
  }
  // A pixel's size at p (per unit of depth in perspective, or constant).
  float footprint(const Vec3& p) const {
    return cam_.orthographic() ? pixel_size_ : pixel_size_ * glm::dot(p - cam_.eye, cam_.forward);
  }

  // The four points (seen along v: their view vectors) are one smooth piece of surface `size`
  // pixels across; m gets their mean, mv its view vector, and `view_cos_ok` whether their view
  // cosines agree too.
  bool smooth(const ShadePoint sp[4], const Vec3 v[4], int size, ShadePoint& m, Vec3& mv,
              bool& view_cos_ok) const {
    m.p = 0.25f * (sp[0].p + sp[1].p + sp[2].p + sp[3].p);
    m.n = normalize_or(sp[0].n + sp[1].n + sp[2].n + sp[3].n, sp[0].n);
    m.uv = 0.25f * (sp[0].uv + sp[1].uv + sp[2].uv + sp[3].uv);
    m.bounce = 0.25f * (sp[0].bounce + sp[1].bounce + sp[2].bounce + sp[3].bounce);
    m.horizon_lift =
        0.25f * (sp[0].horizon_lift + sp[1].horizon_lift + sp[2].horizon_lift + sp[3].horizon_lift);
    const float reach = 2.0f * float(size) * footprint(m.p);
    mv = cam_.view_vector(m.p);
    const float cos_view = glm::dot(m.n, mv);
    view_cos_ok = true;
    for (int i = 0; i < 4; ++i) {
      const Vec2 du = glm::abs(sp[i].uv - m.uv);
      if (glm::dot(sp[i].n, m.n) < kMinNormalDot || glm::length(sp[i].p - m.p) > reach ||
          std::max(du.x, du.y) > kMaxUvSpread)
        return false;
      view_cos_ok &= std::abs(glm::dot(sp[i].n, v[i]) - cos_view) <= kMaxViewCosSpread;
    }
    return true;
  }

  // A 2x2 block seeing several triangles, shaded once at the mean of its four points when they
  // are one smooth piece of surface whose view cosines agree. sp and v get the four points and
  // views (point_at) either way.
  bool shade_block(const Hit* const h[4], ShadePoint sp[4], Vec3 v[4], Vec3& col) const {
    for (int i = 0; i < 4; ++i) {
      const Resolved o = resolve(*h[i]);
      sp[i] = point_at(o.face, o.b1, o.b2, v[i]);
    }
    ShadePoint m;
    Vec3 mv;
    bool view_cos_ok;
    if (!smooth(sp, v, 2, m, mv, view_cos_ok) || !view_cos_ok) return false;
    Vec3 x = sp[0].x_axis + sp[1].x_axis + sp[2].x_axis + sp[3].x_axis;
    x -= glm::dot(x, m.n) * m.n;
    if (glm::dot(x, x) < 1e-12f) return false;  // the four axes cancel: no mean axis
    m.x_axis = glm::normalize(x);
    col = shader_.shade(m, mv);
    return true;
  }

  // The tile's lattice point (i, j), at pixel (x0 + 4 i, y0 + 4 j), shaded once per frame.
  const Corner& corner(int i, int j) {
    const size_t k = lattice_->index(li0_ + i, lj0_ + j);
    if (!lattice_->shaded(k)) shade_corner_once(k, i, j);  // the call only for a point not shaded yet
    return lattice_->point(k);
  }
  [[gnu::noinline]] void shade_corner_once(size_t k, int i, int j) {
    if (!lattice_->claim(k)) return;
    try {
      shade_corner(i, j, lattice_->point(k));
    } catch (...) {
      lattice_->publish(k);  // no tile waits forever on it
      throw;
    }
    lattice_->publish(k);
  }
  void shade_corner(int i, int j, Corner& c) const {
    const Hit h = vis_.hit(r_.x0 + 4 * i, r_.y0 + 4 * j);
    if (h.tri == ~0u) {
      c.shaded = false, c.face = ~0u, c.col = Vec3(0), c.shadow = 0;
      return;
    }
    const Resolved o = resolve(h);
    c.sp = point_at(o.face, o.b1, o.b2, c.v);
    c.col = shader_.shade_tracked(c.sp, c.v, c.shadow);
    c.face = o.face;
    c.shaded = true;
  }

  // Whether every pixel of the cell sees the surface its corners span: on a corner's (flat)
  // triangle, or within `tolerance` of the point the corners interpolate to.
  bool cell_sees_corners(int x, int y, int size, const Corner* const c[4], const ShadePoint sp[4],
                         float tolerance) const {
    const float inv = 1.0f / float(size);
    uint32_t on_corner_face = ~0u;  // the last triangle found on a corner's face (neighbours share it)
    for (int yy = 0; yy < size; ++yy)
      for (int xx = 0; xx < size; ++xx) {
        const Hit h = vis_.hit(x + xx, y + yy);
        if (h.tri == ~0u) return false;
        if (h.tri == on_corner_face) continue;
        const uint32_t f = scratch_.face[h.tri];
        if (f == c[0]->face || f == c[1]->face || f == c[2]->face || f == c[3]->face) {
          on_corner_face = h.tri;
          continue;
        }
        const Resolved o = resolve(h);
        const glm::uvec3 t = g_.triangles[f];
        const Vec3 p =
            (1.0f - o.b1 - o.b2) * g_.positions[t.x] + o.b1 * g_.positions[t.y] + o.b2 * g_.positions[t.z];
        const float fx = inv * float(xx), fy = inv * float(yy);
        const Vec3 q =
            (1 - fy) * ((1 - fx) * sp[0].p + fx * sp[1].p) + fy * ((1 - fx) * sp[2].p + fx * sp[3].p);
        if (glm::length(p - q) > tolerance) return false;
      }
    return true;
  }

  // For a cell across which the view's elevation varies: whether the interpolation predicts the
  // exact shading at the cell's centre, where its error is largest. An 8x8 cell's centre is a
  // lattice point (shaded once, kept for its 4x4 cells).
  bool centre_predicted(int x, int y, int size, int i, int j, const Corner* const c[4]) {
    Vec3 exact;
    if (size == 8) {
      exact = corner(i + 1, j + 1).col;
    } else {
      const Resolved o = resolve(vis_.hit(x + size / 2, y + size / 2));
      exact = shade_at(o.face, o.b1, o.b2);
    }
    const Vec3 e = glm::abs(exact - 0.25f * (c[0]->col + c[1]->col + c[2]->col + c[3]->col));
    return !(std::max({e.x, e.y, e.z}) > kMaxCentreError * std::max({1.0f, exact.x, exact.y, exact.z}));
  }

  const Camera& cam_;
  const SurfaceGeometry& g_;
  const SurfaceShader& shader_;
  const MeshRasterScratch& scratch_;
  const Visibility& vis_;
  const PixelRect r_, dr_;
  Image& color_;
  const float pixel_size_;
  FrameLattice* const lattice_;
  const int li0_, lj0_;  // the tile's first lattice point, in lattice units
};

}  // namespace pelt::surface_detail
