#include <pelt/render/surface_pass.h>

#include <algorithm>
#include <limits>

namespace pelt {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}

ShadePoint interpolate(const SurfaceGeometry& g, uint32_t face, float b1, float b2) {
  const glm::uvec3 t = g.triangles[face];
  const float b0 = 1.0f - b1 - b2;
  ShadePoint sp;
  sp.p = b0 * g.positions[t.x] + b1 * g.positions[t.y] + b2 * g.positions[t.z];
  const Vec3 n = b0 * g.normals[t.x] + b1 * g.normals[t.y] + b2 * g.normals[t.z];
  sp.n = normalize_or(n, g.normals[t.x]);
  sp.x_axis = tangent_axis(b0 * g.x_axes[t.x] + b1 * g.x_axes[t.y] + b2 * g.x_axes[t.z], sp.n);
  if (!g.uvs.empty()) sp.uv = b0 * g.uvs[t.x] + b1 * g.uvs[t.y] + b2 * g.uvs[t.z];
  return sp;
}

void depth_pass(const Camera& cam, const SurfaceGeometry& g, MeshRasterScratch& scratch, DepthImage& depth,
                int tile_size) {
  prepare_mesh_raster(cam, g.positions, g.triangles, false, tile_size, scratch);
  depth.reshape(cam.width, cam.height, 1);
  for_each_mesh_tile(cam, scratch, [&](const PixelRect& r, const PixelRect&, auto&& fragments) {
    // The tile's depths in a small buffer (stays in cache), written out once.
    const int tw = r.x1 - r.x0;
    thread_local std::vector<float> d;
    const size_t n = size_t(tw) * size_t(r.y1 - r.y0);
    d.assign(n + 3, kInf);  // 3 spare: a group's lanes past the last pixel (stored back unchanged)
    float far = -1.0f;      // the tile's farthest depth once the front faces are in
    fragments(
        [&](uint32_t, int x, int y, I4 mask, F4 z, F4, F4) {
          float* o = d.data() + size_t(y - r.y0) * tw + size_t(x - r.x0);
          const F4 cur = load4(o);
          store4(o, ((z < cur) & mask) ? z : cur);
        },
        [&](const ScreenTriangle& t) {
          if (far < 0) far = tile_far_depth(d.data(), n);
          return nearest_depth(t) > far;
        });
    for (int y = r.y0; y < r.y1; ++y) std::copy_n(d.data() + size_t(y - r.y0) * tw, tw, depth.pixel(r.x0, y));
  });
}

void surface_pass(const Camera& cam, const SurfaceGeometry& g, const SurfaceShader& shader,
                  MeshRasterScratch& scratch, SurfaceLayer& out, int tile_size, int shading_rate,
                  bool write_depth) {
  // Blocks (rate 2) and lattice cells (rates 4 and 8) are aligned to multiples of their size in
  // the image, so the image does not depend on the tile size; a cell's far corners lie one pixel
  // into the next tiles, which each tile therefore also draws (an apron of 1).
  const int step = shading_rate >= 8 ? 8 : shading_rate >= 4 ? 4 : shading_rate >= 2 ? 2 : 1;
  tile_size = (tile_size + step - 1) / step * step;
  prepare_mesh_raster(cam, g.positions, g.triangles, false, tile_size, scratch, step >= 4 ? 1 : 0);
  out.color.reshape(cam.width, cam.height, 4);
  if (write_depth)
    out.depth.reshape(cam.width, cam.height, 1);
  else
    out.depth = DepthImage();
  // The visibility buffer, per pixel of a tile's drawn rectangle: the nearest fragment's depth, its
  // screen triangle (an index into scratch.tris; ~0u where nothing was drawn) and its screen-space
  // weights, in separate arrays (the depth test runs four pixels at a time). The mesh face and
  // perspective-correct barycentrics are derived only where a hit is read (resolve() below):
  // most pixels of a lattice cell are only checked for their face, never shaded.
  struct Hit {
    uint32_t tri;
    float l1, l2;
  };
  for_each_mesh_tile(cam, scratch, [&](const PixelRect& r, const PixelRect& dr, auto&& fragments) {
    const int dw = dr.x1 - dr.x0;
    thread_local std::vector<float> hz, hl1, hl2;
    thread_local std::vector<int32_t> htri;  // ~0u is -1: triangle indices stay below 2^31
    const size_t n = size_t(dw) * size_t(dr.y1 - dr.y0);
    // Three spare entries: a group's lanes past the last pixel (loaded and stored back unchanged).
    hz.assign(n + 3, kInf), htri.assign(n + 3, -1), hl1.resize(n + 3), hl2.resize(n + 3);
    // Nearest fragment per pixel; ties go to the lower triangle (face order), so the result is
    // order-free (and a pixel of the apron is what its own tile finds).
    float far = -1.0f;  // the farthest depth once the front faces are in
    I4 drew = {0, 0, 0, 0};
    fragments(
        [&](uint32_t ti, int x, int y, I4 mask, F4 z, F4 l1, F4 l2) {
          const size_t i = size_t(y - dr.y0) * dw + size_t(x - dr.x0);
          const F4 cz = load4(hz.data() + i);
          const I4 ct = load4(htri.data() + i), t4 = I4{0, 0, 0, 0} + int32_t(ti);
          // An empty pixel's depth is +inf, so its triangle (-1) never decides.
          const I4 m = ((z < cz) | ((z == cz) & (t4 < ct))) & mask;
          store4(hz.data() + i, m ? z : cz);
          store4(htri.data() + i, m ? t4 : ct);
          store4(hl1.data() + i, m ? l1 : load4(hl1.data() + i));
          store4(hl2.data() + i, m ? l2 : load4(hl2.data() + i));
          drew |= m;
        },
        [&](const ScreenTriangle& t) {
          if (far < 0) far = tile_far_depth(hz.data(), n);
          return nearest_depth(t) > far;
        });
    const int tw = r.x1 - r.x0;
    if (write_depth)
      for (int y = r.y0; y < r.y1; ++y)
        std::copy_n(hz.data() + size_t(y - dr.y0) * dw, tw, out.depth.pixel(r.x0, y));
    if (lane_bits(drew) == 0) {  // background only
      for (int y = r.y0; y < r.y1; ++y) std::fill(out.color.pixel(r.x0, y), out.color.pixel(r.x1, y), 0.0f);
      return;
    }
    // A hit's mesh face (~0u where nothing was drawn), and its face and barycentrics.
    auto face_of = [&](const Hit& h) { return h.tri == ~0u ? ~0u : scratch.face[h.tri]; };
    struct Resolved {
      uint32_t face;
      float b1, b2;
    };
    auto resolve = [&](const Hit& h) {
      Resolved o;
      o.face = scratch.face[h.tri];
      perspective_barycentrics(scratch.tris[h.tri], h.l1, h.l2, o.b1, o.b2);
      return o;
    };
    // The shading inputs at a hit, the normal turned toward the eye (a back face seen through a
    // hole is shaded as seen).
    auto point_at = [&](uint32_t face, float b1, float b2, Vec3& v) {
      ShadePoint sp = interpolate(g, face, b1, b2);
      v = cam.view_vector(sp.p);
      if (glm::dot(sp.n, v) < 0) sp.n = -sp.n;
      return sp;
    };
    auto shade_at = [&](uint32_t face, float b1, float b2) {
      Vec3 v;
      const ShadePoint sp = point_at(face, b1, b2, v);
      return shader.shade(sp, v);
    };
    auto put = [&](int x, int y, const Vec3& c) {
      float* o = out.color.pixel(x, y);
      o[0] = c.x, o[1] = c.y, o[2] = c.z, o[3] = 1.0f;
    };
    auto hit = [&](int x, int y) {
      const size_t i = size_t(y - dr.y0) * dw + size_t(x - dr.x0);
      return Hit{uint32_t(htri[i]), hl1[i], hl2[i]};
    };
    // A block of pixels seeing several triangles is still one smooth piece of surface when its
    // corner points lie within a few pixels' footprint of each other and their normals and
    // texture coordinates agree: it is then shaded from its corners (with ~60-pixel triangles, as
    // on the bunny at 1024 x 1024, most blocks straddle a triangle edge). Silhouettes, creases,
    // depth steps, uv seams and grazing views fail the test and are shaded finer.
    constexpr float kMinNormalDot = 0.98f;             // about 11 degrees
    const float pixel_size = cam.pixel_size_at(1.0f);  // per unit of depth (perspective), or constant
    auto footprint = [&](const Vec3& p) {
      return cam.orthographic() ? pixel_size : pixel_size * glm::dot(p - cam.eye, cam.forward);
    };
    constexpr float kMaxUvSpread = 1.0f / 64.0f;
    // Near silhouettes the BTF changes fastest, with the view's elevation, which the normal test
    // alone lets vary from ~80 to 90 degrees: the cosine of the view to the normal must also agree.
    constexpr float kMaxViewCosSpread = 0.05f;
    constexpr float kMaxCentreError = 0.005f;  // lattice cells whose view cosines disagree, see below
    // The four points are one smooth piece of surface `size` pixels across; m gets their mean,
    // and `view_cos_ok` whether their view cosines agree too.
    auto smooth = [&](const ShadePoint sp[4], int size, ShadePoint& m, bool& view_cos_ok) {
      m.p = 0.25f * (sp[0].p + sp[1].p + sp[2].p + sp[3].p);
      m.n = normalize_or(sp[0].n + sp[1].n + sp[2].n + sp[3].n, sp[0].n);
      m.uv = 0.25f * (sp[0].uv + sp[1].uv + sp[2].uv + sp[3].uv);
      const float reach = 2.0f * float(size) * footprint(m.p);
      const float cos_view = glm::dot(m.n, cam.view_vector(m.p));
      view_cos_ok = true;
      for (int i = 0; i < 4; ++i) {
        const Vec2 du = glm::abs(sp[i].uv - m.uv);
        if (glm::dot(sp[i].n, m.n) < kMinNormalDot || glm::length(sp[i].p - m.p) > reach ||
            std::max(du.x, du.y) > kMaxUvSpread)
          return false;
        view_cos_ok &= std::abs(glm::dot(sp[i].n, cam.view_vector(sp[i].p)) - cos_view) <= kMaxViewCosSpread;
      }
      return true;
    };
    // Rate 2: a 2x2 block seeing one triangle is shaded once at its mean barycentrics; one seeing
    // several, once at the mean of its four points when they pass the test above; else per pixel.
    auto shade_block = [&](const Hit* const h[4], Vec3& col) {
      ShadePoint sp[4];
      Vec3 v[4];
      for (int i = 0; i < 4; ++i) {
        const Resolved o = resolve(*h[i]);
        sp[i] = point_at(o.face, o.b1, o.b2, v[i]);
      }
      ShadePoint m;
      bool view_cos_ok;
      if (!smooth(sp, 2, m, view_cos_ok) || !view_cos_ok) return false;
      Vec3 x = sp[0].x_axis + sp[1].x_axis + sp[2].x_axis + sp[3].x_axis;
      x -= glm::dot(x, m.n) * m.n;
      if (glm::dot(x, x) < 1e-12f) return false;
      m.x_axis = glm::normalize(x);
      col = shader.shade(m, cam.view_vector(m.p));
      return true;
    };
    auto per_pixel = [&](int x0, int y0, int x1, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const Hit h = hit(x, y);
          if (h.tri != ~0u) {
            const Resolved o = resolve(h);
            put(x, y, shade_at(o.face, o.b1, o.b2));
          } else {
            float* o = out.color.pixel(x, y);
            o[0] = o[1] = o[2] = o[3] = 0.0f;
          }
        }
    };
    auto block2 = [&](int x, int y) {
      if (x + 1 < r.x1 && y + 1 < r.y1) {
        const Hit a = hit(x, y), b = hit(x + 1, y), c = hit(x, y + 1), d = hit(x + 1, y + 1);
        if ((a.tri & b.tri & c.tri & d.tri) == ~0u) {  // background
          std::fill_n(out.color.pixel(x, y), 8, 0.0f);
          std::fill_n(out.color.pixel(x, y + 1), 8, 0.0f);
          return;
        }
        const uint32_t fa = face_of(a);
        if (fa != ~0u && fa == face_of(b) && fa == face_of(c) && fa == face_of(d)) {
          const Resolved ra = resolve(a), rb = resolve(b), rc = resolve(c), rd = resolve(d);
          const Vec3 col =
              shade_at(fa, 0.25f * (ra.b1 + rb.b1 + rc.b1 + rd.b1), 0.25f * (ra.b2 + rb.b2 + rc.b2 + rd.b2));
          put(x, y, col), put(x + 1, y, col), put(x, y + 1, col), put(x + 1, y + 1, col);
          return;
        }
        const Hit* const four[4] = {&a, &b, &c, &d};
        Vec3 col;
        if (a.tri != ~0u && b.tri != ~0u && c.tri != ~0u && d.tri != ~0u && shade_block(four, col)) {
          put(x, y, col), put(x + 1, y, col), put(x, y + 1, col), put(x + 1, y + 1, col);
          return;
        }
      }
      per_pixel(x, y, std::min(x + 2, r.x1), std::min(y + 2, r.y1));
    };
    if (step == 1) {
      per_pixel(r.x0, r.y0, r.x1, r.y1);
      return;
    }
    if (step == 2) {
      for (int y = r.y0; y < r.y1; y += 2)
        for (int x = r.x0; x < r.x1; x += 2) block2(x, y);
      return;
    }
    // Rates 4 and 8: the BTF evaluated exactly at the pixels of a 4- (8-) pixel lattice and
    // interpolated bilinearly over each cell whose corners are one smooth piece of surface (the
    // test above) and whose pixels all see it: each on a corner's triangle, or within a pixel's
    // footprint of the point the corners interpolate to (no occluder, hole or step inside). Where
    // only the view cosines disagree (the view's elevation changing across the cell, near
    // silhouettes), the cell is kept when its interpolation predicts the exact shading at its
    // centre. Other cells split (8 into 4, 4 into 2x2 blocks). The lattice points a tile's cells
    // share are shaded once, on demand.
    struct Corner {
      int8_t state = 0;  // 0: not yet looked at; 1: shaded; -1: background
      uint32_t face = ~0u;
      ShadePoint sp;
      Vec3 col;
    };
    const int lw = (dr.x1 - r.x0 + 3) / 4;  // lattice points per row (those inside the drawn rectangle)
    const int lh = (dr.y1 - r.y0 + 3) / 4;
    thread_local std::vector<Corner> lattice;
    lattice.assign(size_t(lw) * size_t(lh), Corner{});
    auto corner = [&](int i, int j) -> const Corner& {
      Corner& c = lattice[size_t(j) * lw + i];
      if (c.state == 0) {
        const Hit h = hit(r.x0 + 4 * i, r.y0 + 4 * j);
        if (h.tri == ~0u) {
          c.state = -1;
        } else {
          const Resolved o = resolve(h);
          Vec3 v;
          c.sp = point_at(o.face, o.b1, o.b2, v);
          c.col = shader.shade(c.sp, v);
          c.face = o.face;
          c.state = 1;
        }
      }
      return c;
    };
    auto cell = [&](int x, int y, int size) {
      // The cell's far corners must exist: inside the drawn rectangle (not past the image).
      if (x + size >= dr.x1 || y + size >= dr.y1 || x + size > r.x1 || y + size > r.y1) return false;
      const int i = (x - r.x0) / 4, j = (y - r.y0) / 4, d = size / 4;
      const Corner* c[4] = {&corner(i, j), &corner(i + d, j), &corner(i, j + d), &corner(i + d, j + d)};
      ShadePoint sp[4];
      for (int k = 0; k < 4; ++k) {
        if (c[k]->state != 1) return false;
        sp[k] = c[k]->sp;
      }
      ShadePoint m;
      bool view_cos_ok;
      if (!smooth(sp, size, m, view_cos_ok)) return false;
      const float tolerance = footprint(m.p), inv = 1.0f / float(size);
      for (int yy = 0; yy < size; ++yy)
        for (int xx = 0; xx < size; ++xx) {
          const Hit h = hit(x + xx, y + yy);
          if (h.tri == ~0u) return false;
          const uint32_t f = scratch.face[h.tri];
          if (f == c[0]->face || f == c[1]->face || f == c[2]->face || f == c[3]->face)
            continue;  // on a corner's (flat) triangle
          const Resolved o = resolve(h);
          const glm::uvec3 t = g.triangles[f];
          const Vec3 p =
              (1.0f - o.b1 - o.b2) * g.positions[t.x] + o.b1 * g.positions[t.y] + o.b2 * g.positions[t.z];
          const float fx = inv * float(xx), fy = inv * float(yy);
          const Vec3 q =
              (1 - fy) * ((1 - fx) * sp[0].p + fx * sp[1].p) + fy * ((1 - fx) * sp[2].p + fx * sp[3].p);
          if (glm::length(p - q) > tolerance) return false;
        }
      if (!view_cos_ok) {
        // The view's elevation varies across the cell: keep the interpolation only where it
        // predicts the exact shading at the cell's centre, where its error is largest.
        // The tolerance: 0.005 of the radiance (of 1 below 1, the usual range), about an 8-bit step.
        // An 8x8 cell's centre is a lattice point (shaded once, kept for its 4x4 cells).
        Vec3 exact;
        if (size == 8) {
          exact = corner(i + 1, j + 1).col;
        } else {
          const Hit h = hit(x + size / 2, y + size / 2);
          const Resolved o = resolve(h);
          exact = shade_at(o.face, o.b1, o.b2);
        }
        const Vec3 e = glm::abs(exact - 0.25f * (c[0]->col + c[1]->col + c[2]->col + c[3]->col));
        if (std::max({e.x, e.y, e.z}) > kMaxCentreError * std::max({1.0f, exact.x, exact.y, exact.z}))
          return false;
      }
      for (int yy = 0; yy < size; ++yy) {
        const float fy = inv * float(yy);
        const Vec3 left = (1 - fy) * c[0]->col + fy * c[2]->col,
                   right = (1 - fy) * c[1]->col + fy * c[3]->col;
        for (int xx = 0; xx < size; ++xx) put(x + xx, y + yy, left + (inv * float(xx)) * (right - left));
      }
      return true;
    };
    auto cell4 = [&](int x, int y) {
      if (cell(x, y, 4)) return;
      for (int yy = y; yy < std::min(y + 4, r.y1); yy += 2)
        for (int xx = x; xx < std::min(x + 4, r.x1); xx += 2) block2(xx, yy);
    };
    for (int y = r.y0; y < r.y1; y += step)
      for (int x = r.x0; x < r.x1; x += step) {
        if (step == 8 && cell(x, y, 8)) continue;
        for (int yy = y; yy < std::min(y + step, r.y1); yy += 4)
          for (int xx = x; xx < std::min(x + step, r.x1); xx += 4) cell4(xx, yy);
      }
  });
}

}  // namespace pelt
