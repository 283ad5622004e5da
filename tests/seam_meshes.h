#pragma once
// Small meshes with uv seams, as text, for the seam tests (geometry and render).

#include <pelt/core/math.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace pelt::testing {

namespace seam_detail {

inline std::string fmt(const char* f, double a, double b, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// Unit sphere vertex at latitude ring i of `rings` (0 = +y pole) and meridian j of `segments`.
inline Vec3 sphere_point(int i, int j, int rings, int segments) {
  const double theta = 3.14159265358979 * i / rings, phi = 2 * 3.14159265358979 * (j % segments) / segments;
  return Vec3(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
              float(std::sin(theta) * std::sin(phi)));
}

// A UV sphere: its distinct positions and its triangles' corners, each corner with the position
// it uses and the (ring, column) of its uv; column `segments` is the seam's second side (u = 1)
// and a pole's column is its segment.
struct Corner {
  int pos, ring, col;
};
struct Sphere {
  std::vector<Vec3> pos;       // north pole, rings 1 .. rings-1, south pole
  std::vector<Corner> corner;  // three per triangle, counter-clockwise seen from outside
};

inline Sphere sphere(int rings, int segments) {
  Sphere s;
  s.pos.push_back(Vec3(0, 1, 0));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) s.pos.push_back(sphere_point(i, j, rings, segments));
  s.pos.push_back(Vec3(0, -1, 0));
  const int south = int(s.pos.size()) - 1;
  auto at = [&](int i, int j) {
    return Corner{i == 0 ? 0 : i == rings ? south : 1 + (i - 1) * segments + j % segments, i, j};
  };
  auto tri = [&](Corner a, Corner b, Corner c) {
    const Vec3 pa = s.pos[size_t(a.pos)], pb = s.pos[size_t(b.pos)], pc = s.pos[size_t(c.pos)];
    if (glm::dot(glm::cross(pb - pa, pc - pa), pa + pb + pc) < 0) std::swap(b, c);
    s.corner.insert(s.corner.end(), {a, b, c});
  };
  for (int j = 0; j < segments; ++j) {
    tri(at(0, j), at(1, j), at(1, j + 1));
    for (int i = 1; i + 1 < rings; ++i) {
      tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
    tri(at(rings, j), at(rings - 1, j + 1), at(rings - 1, j));
  }
  return s;
}

// uv of a corner: the poles get one uv per segment (the middle of their column).
inline Vec2 sphere_uv(int ring, int col, int rings, int segments) {
  const bool pole = ring == 0 || ring == rings;
  return Vec2((float(col) + (pole ? 0.5f : 0.0f)) / float(segments), float(ring) / float(rings));
}

}  // namespace seam_detail

// A UV sphere (unit radius, poles on y) as OBJ. With uvs, the uv chart's seam runs along the
// meridian at u = 0 / 1 and each pole has one uv per segment, so the loader splits those
// vertices; without uvs every position is one vertex.
inline std::string uv_sphere_obj(int rings, int segments, bool with_uvs) {
  const seam_detail::Sphere s = seam_detail::sphere(rings, segments);
  std::string out = "# uv sphere\n";
  for (const Vec3& p : s.pos) out += seam_detail::fmt("v %.9g %.9g %.9g\n", p.x, p.y, p.z);
  // One vt per (ring, column) used, numbered in order of first use.
  std::vector<int> vt(size_t((rings + 1) * (segments + 1)), 0);
  auto slot = [&](const seam_detail::Corner& c) -> int& {
    return vt[size_t(c.ring * (segments + 1) + c.col)];
  };
  int next = 1;
  for (const seam_detail::Corner& c : s.corner) {
    if (slot(c)) continue;
    slot(c) = next++;
    const Vec2 uv = seam_detail::sphere_uv(c.ring, c.col, rings, segments);
    if (with_uvs) out += seam_detail::fmt("vt %.9g %.9g\n", uv.x, uv.y);
  }
  for (size_t k = 0; k < s.corner.size(); ++k) {
    const seam_detail::Corner& c = s.corner[k];
    out += k % 3 == 0 ? "f " : " ";
    out += std::to_string(c.pos + 1);
    if (with_uvs) out += '/', out += std::to_string(slot(c));
    if (k % 3 == 2) out += "\n";
  }
  return out;
}

// The same sphere as OFF, which has no uvs: with `repeat_seam` the file itself repeats the
// positions of the seam meridian and the poles (one vertex per uv, as a PLY or glTF export
// writes them), else each position once.
inline std::string uv_sphere_off(int rings, int segments, bool repeat_seam) {
  const seam_detail::Sphere s = seam_detail::sphere(rings, segments);
  std::vector<Vec3> verts;
  std::vector<int> tri;
  if (repeat_seam) {
    std::vector<int> index(size_t((rings + 1) * (segments + 1)), -1);  // per (ring, column)
    for (const seam_detail::Corner& c : s.corner) {
      int& id = index[size_t(c.ring * (segments + 1) + c.col)];
      if (id < 0) id = int(verts.size()), verts.push_back(s.pos[size_t(c.pos)]);
      tri.push_back(id);
    }
  } else {
    verts = s.pos;
    for (const seam_detail::Corner& c : s.corner) tri.push_back(c.pos);
  }
  std::string out = "OFF\n";
  out += std::to_string(verts.size()) + ' ' + std::to_string(tri.size() / 3) + " 0\n";
  for (const Vec3& p : verts) out += seam_detail::fmt("%.9g %.9g %.9g\n", p.x, p.y, p.z);
  for (size_t c = 0; c < tri.size(); c += 3)
    out += "3", out += seam_detail::fmt(" %.0f %.0f %.0f\n", tri[c], tri[c + 1], tri[c + 2]);
  return out;
}

// The unit cube [0, 1]^3 as OBJ with its own uv square on each face: 24 vertices, creases of 90°.
inline std::string uv_cube_obj() {
  std::string out = "# cube\n";
  for (int i = 0; i < 8; ++i) out += seam_detail::fmt("v %g %g %g\n", i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // Faces as corner lists, counter-clockwise from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f)
    for (int k = 0; k < 4; ++k)
      out += seam_detail::fmt("vt %g %g\n", (k == 1 || k == 2) * 0.25 + f, k >= 2 ? 0.25 : 0);
  for (int f = 0; f < 6; ++f) {
    out += "f";
    for (int k = 0; k < 4; ++k) out += seam_detail::fmt(" %.0f/%.0f", faces[f][k] + 1, f * 4 + k + 1);
    out += "\n";
  }
  return out;
}

}  // namespace pelt::testing
