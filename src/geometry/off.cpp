// Object File Format: "OFF" (or NOFF/COFF/CNOFF/STOFF variants: per-vertex normals, colours,
// texture coordinates), then counts "nv nf ne", nv vertex lines, nf face lines "k i0 ... ik-1"
// (with optional face colour after the indices). Free-form whitespace, '#' comments.

#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/text.h>

#include "text_scan.h"

namespace pelt {

Mesh parse_off(const std::string& bytes, const std::string& file, const MeshOptions& options) {
  TextScan s(bytes, file);
  std::string_view head = s.token();
  bool has_st = false, has_c = false, has_n = false;
  std::string_view h = head;
  if (h.size() >= 2 && h.substr(0, 2) == "ST") has_st = true, h.remove_prefix(2);
  if (!h.empty() && h[0] == 'C') has_c = true, h.remove_prefix(1);
  if (!h.empty() && h[0] == 'N') has_n = true, h.remove_prefix(1);
  if (h != "OFF") s.fail("expected an OFF header, got " + quote_bytes(head, 20));
  const int64_t nv = s.integer("the vertex count"), nf = s.integer("the face count");
  s.integer("the edge count");
  if (nv < 0 || nf < 0) s.fail("negative element count");
  // Each vertex takes at least 6 bytes of text ("0 0 0\n"), each face at least 8: a count larger
  // than the file allows is refused before allocating.
  if (size_t(nv) > bytes.size() / 6 + 1 || size_t(nf) > bytes.size() / 8 + 1) {
    s.fail("element counts (" + std::to_string(nv) + " vertices, " + std::to_string(nf) +
           " faces) are larger than the file can hold");
  }
  RawMesh raw;
  raw.positions.reserve(size_t(nv));
  for (int64_t i = 0; i < nv; ++i) {
    const double x = s.number("a vertex x"), y = s.number("a vertex y"), z = s.number("a vertex z");
    raw.positions.emplace_back(float(x), float(y), float(z));
    if (has_n) {
      const double a = s.number("a normal x"), b = s.number("a normal y"), c = s.number("a normal z");
      raw.normals.emplace_back(float(a), float(b), float(c));
    }
    if (has_c) {
      // Colours are 3 or 4 numbers and pelt does not use them: skip the rest of the vertex line
      // (COFF files keep one vertex per line in practice). Texture coordinates after colours are
      // not read.
      s.skip_line();
    } else if (has_st) {
      const double u = s.number("a texture u"), v = s.number("a texture v");
      raw.uvs.emplace_back(float(u), float(v));
    }
  }
  raw.polygons.reserve(size_t(nf));
  for (int64_t f = 0; f < nf; ++f) {
    const int64_t k = s.integer("a face's vertex count");
    if (k < 0 || k > 1000000)
      s.fail("face " + std::to_string(f + 1) + " has an invalid vertex count " + std::to_string(k));
    std::vector<uint32_t> poly;
    poly.reserve(size_t(k));
    for (int64_t j = 0; j < k; ++j) {
      const int64_t idx = s.integer("a vertex index");
      if (idx < 0 || idx >= nv) {
        s.fail("face " + std::to_string(f + 1) + " refers to vertex " + std::to_string(idx) +
               " but there are only " + std::to_string(nv) + " (indices start at 0)");
      }
      poly.push_back(uint32_t(idx));
    }
    s.skip_line();  // optional face colour
    raw.polygons.push_back(std::move(poly));
  }
  return finalize_mesh(std::move(raw), file, options);
}

}  // namespace pelt
