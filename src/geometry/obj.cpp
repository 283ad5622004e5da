// Wavefront OBJ: v, vt, vn and f (polygons, fan-triangulated; negative indices count back from
// the end). Corners are welded by (position, uv) pair; normals given per corner are averaged per
// welded vertex, which smooths files that store one normal per face (as the bundled bunny does).
// Computed normals (no vn) are continuous across the uv seams this welding splits: finalize_mesh
// joins the vertices at one position (see mesh.h, "Seams").
// Other statements (o, g, s, usemtl, mtllib, l, p) are ignored.

#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>
#include <pelt/core/text.h>

#include "text_scan.h"

#include <unordered_map>

namespace pelt {
namespace {

struct Corner {
  int64_t v = 0, vt = -1, vn = -1;
};

int64_t resolve(int64_t idx, size_t count, const TextScan& s, const char* what) {
  if (idx > 0 && size_t(idx) <= count) return idx - 1;
  if (idx < 0 && size_t(-idx) <= count) return int64_t(count) + idx;
  s.fail(std::string(what) + " index " + std::to_string(idx) + " is out of range (" + std::to_string(count) +
         " defined so far)");
}

Corner parse_corner(std::string_view t, const TextScan& s, size_t nv, size_t nvt, size_t nvn) {
  Corner c;
  int64_t vals[3] = {0, 0, 0};
  bool present[3] = {false, false, false};
  size_t field = 0, b = 0;
  for (size_t i = 0; i <= t.size(); ++i) {
    if (i == t.size() || t[i] == '/') {
      if (field > 2) s.fail("malformed face corner " + quote_bytes(t));
      if (i > b) {
        auto [p, ec] = std::from_chars(t.data() + b, t.data() + i, vals[field]);
        if (ec != std::errc() || p != t.data() + i) s.fail("malformed face corner " + quote_bytes(t));
        present[field] = true;
      }
      ++field;
      b = i + 1;
    }
  }
  if (!present[0]) s.fail("face corner " + quote_bytes(t) + " has no vertex index");
  c.v = resolve(vals[0], nv, s, "vertex");
  if (present[1]) c.vt = resolve(vals[1], nvt, s, "texture coordinate");
  if (present[2]) c.vn = resolve(vals[2], nvn, s, "normal");
  return c;
}

}  // namespace

Mesh parse_obj(const std::string& bytes, const std::string& file, const MeshOptions& options) {
  TextScan s(bytes, file);
  std::vector<Vec3> v, vn;
  std::vector<Vec2> vt;
  std::vector<std::vector<Corner>> faces;
  bool any_vt = false, any_vn = false;
  for (;;) {
    const std::string_view kw = s.token();  // a statement's keyword, past blank lines and comments
    if (kw.empty()) break;
    if (kw == "v") {
      const double x = s.number("a vertex x", true), y = s.number("a vertex y", true),
                   z = s.number("a vertex z", true);
      v.emplace_back(float(x), float(y), float(z));
    } else if (kw == "vt") {
      const double x = s.number("a texture u", true);
      double y = 0;
      const std::string_view t = s.token_on_line();
      if (!t.empty() && !TextScan::parse_double(t, y)) s.fail("expected a texture v, got " + quote_bytes(t));
      vt.emplace_back(float(x), float(y));
    } else if (kw == "vn") {
      const double x = s.number("a normal x", true), y = s.number("a normal y", true),
                   z = s.number("a normal z", true);
      vn.emplace_back(float(x), float(y), float(z));
    } else if (kw == "f") {
      std::vector<Corner> f;
      for (std::string_view t = s.token_on_line(); !t.empty(); t = s.token_on_line()) {
        f.push_back(parse_corner(t, s, v.size(), vt.size(), vn.size()));
      }
      if (f.empty()) s.fail("face with no vertices");
      for (const Corner& c : f) any_vt |= c.vt >= 0, any_vn |= c.vn >= 0;
      faces.push_back(std::move(f));
    }
    s.skip_line();  // the rest: optional w, vertex colours, other statements (o, g, s, usemtl, ...)
  }
  if (faces.empty()) {
    if (v.empty()) throw InputError(file, "mesh has no vertices");
    throw InputError(file, "mesh has no faces");
  }

  // Weld corners by (v, vt).
  RawMesh raw;
  std::unordered_map<uint64_t, uint32_t> index;
  std::vector<Vec3> normal_sum;
  for (const auto& f : faces) {
    std::vector<uint32_t> poly;
    poly.reserve(f.size());
    for (const Corner& c : f) {
      const uint64_t key = (uint64_t(c.v) << 32) | uint64_t(c.vt + 1);
      auto [it, inserted] = index.try_emplace(key, uint32_t(raw.positions.size()));
      if (inserted) {
        raw.positions.push_back(v[size_t(c.v)]);
        if (any_vt) raw.uvs.push_back(c.vt >= 0 ? vt[size_t(c.vt)] : Vec2(0));
        if (any_vn) normal_sum.push_back(Vec3(0));
      }
      if (any_vn && c.vn >= 0) normal_sum[it->second] += vn[size_t(c.vn)];
      poly.push_back(it->second);
    }
    raw.polygons.push_back(std::move(poly));
  }
  if (any_vn) raw.normals = std::move(normal_sum);  // zero sums fall back to computed normals
  return finalize_mesh(std::move(raw), file, options);
}

}  // namespace pelt
