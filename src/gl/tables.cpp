#include <pelt/gl/tables.h>

#include <algorithm>
#include <bit>

namespace pelt::gl {

namespace {

uint32_t fbits(float f) {
  return std::bit_cast<uint32_t>(f);
}

}  // namespace

std::vector<uint32_t> hemisphere_table(const HemisphereInterpolator& h) {
  const std::vector<Vec2>& pts = h.points();
  const auto& tris = h.triangles();
  const auto& recs = h.triangle_records();
  const auto& edges = h.boundary_edges();
  std::vector<uint32_t> out(12, 0);
  out[0] = uint32_t(pts.size());
  out[1] = uint32_t(tris.size());
  out[2] = uint32_t(edges.size());
  out[3] = uint32_t(HemisphereInterpolator::kGrid);
  out[4] = fbits(h.grid_half());
  auto lists = [&](const std::vector<uint32_t>& starts, const std::vector<uint16_t>& items, int start_slot,
                   int list_slot) {
    out[size_t(start_slot)] = uint32_t(out.size());
    out.insert(out.end(), starts.begin(), starts.end());
    out[size_t(list_slot)] = uint32_t(out.size());
    out.insert(out.end(), items.begin(), items.end());
  };
  out[5] = uint32_t(out.size());
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& m = recs[t];
    out.insert(out.end(), {fbits(m.origin.x), fbits(m.origin.y), fbits(m.m00), fbits(m.m01), fbits(m.m10),
                           fbits(m.m11), tris[t][0], tris[t][1], tris[t][2]});
  }
  lists(h.cell_triangle_starts(), h.cell_triangles(), 6, 7);
  out[8] = uint32_t(out.size());
  for (const auto& e : edges) out.insert(out.end(), {e[0], e[1]});
  out[9] = uint32_t(out.size());
  for (const Vec2& p : pts) out.insert(out.end(), {fbits(p.x), fbits(p.y)});
  lists(h.cell_edge_starts(), h.cell_edges(), 10, 11);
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
