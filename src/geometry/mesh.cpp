#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <numbers>
#include <unordered_map>

namespace fs = std::filesystem;

namespace pelt {

Bounds Mesh::bounds() const {
  Bounds b;
  for (const Vec3& p : positions) b.extend(p);
  return b;
}

double Mesh::triangle_area(size_t t) const {
  const auto& tri = triangles[t];
  const DVec3 a(positions[tri.x]), b(positions[tri.y]), c(positions[tri.z]);
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

double Mesh::surface_area() const {
  double sum = 0;
  for (size_t t = 0; t < triangles.size(); ++t) sum += triangle_area(t);
  return sum;
}

Vec3 Mesh::face_normal(size_t t) const {
  const auto& tri = triangles[t];
  const Vec3 n = glm::cross(positions[tri.y] - positions[tri.x], positions[tri.z] - positions[tri.x]);
  return normalize_or(n, Vec3(0, 0, 1), 0.0f);
}

namespace {

// Per-vertex sums of unit face normals, each weighted by the face's angle at the vertex.
std::vector<DVec3> angle_weighted_sums(const std::vector<Vec3>& pos, const std::vector<glm::uvec3>& tris) {
  std::vector<DVec3> acc(pos.size(), DVec3(0));
  for (const auto& t : tris) {
    const DVec3 p[3] = {DVec3(pos[t.x]), DVec3(pos[t.y]), DVec3(pos[t.z])};
    const DVec3 fn = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double len = glm::length(fn);
    if (!(len > 0)) continue;
    const DVec3 n = fn / len;
    for (int k = 0; k < 3; ++k) {
      const DVec3 e1 = p[(k + 1) % 3] - p[k], e2 = p[(k + 2) % 3] - p[k];
      const double angle = 2.0 * std::atan2(glm::length(e1 / glm::length(e1) - e2 / glm::length(e2)),
                                            glm::length(e1 / glm::length(e1) + e2 / glm::length(e2)));
      acc[t[k]] += angle * n;
    }
  }
  return acc;
}

Vec3 unit_or_z(const DVec3& v) {
  const double len = glm::length(v);
  return len > 0 ? Vec3(v / len) : Vec3(0, 0, 1);  // isolated vertex: any unit vector
}

// Union-find over vertex indices; the root of a set is its smallest member.
struct Sets {
  std::vector<uint32_t> parent;
  explicit Sets(size_t n) : parent(n) {
    for (size_t i = 0; i < n; ++i) parent[i] = uint32_t(i);
  }
  uint32_t find(uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void join(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

std::vector<Vec3> angle_weighted_normals(const std::vector<Vec3>& pos, const std::vector<glm::uvec3>& tris) {
  const std::vector<DVec3> acc = angle_weighted_sums(pos, tris);
  std::vector<Vec3> out(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) out[i] = unit_or_z(acc[i]);
  return out;
}

std::vector<uint32_t> weld_positions(const std::vector<Vec3>& pos) {
  struct Key {
    float x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }  // +0 == -0
  };
  struct Hash {
    size_t operator()(const Key& k) const {
      // Adding +0 turns -0 into +0, so equal keys hash alike.
      const uint32_t a = std::bit_cast<uint32_t>(k.x + 0.0f), b = std::bit_cast<uint32_t>(k.y + 0.0f),
                     c = std::bit_cast<uint32_t>(k.z + 0.0f);
      uint64_t h = (uint64_t(a) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(b) + 0x632BE59BD9B4E019ull);
      h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ull ^ uint64_t(c);
      return size_t(h ^ (h >> 32));
    }
  };
  std::unordered_map<Key, uint32_t, Hash> first;
  first.reserve(pos.size());
  std::vector<uint32_t> rep(pos.size());
  for (size_t i = 0; i < pos.size(); ++i)
    rep[i] = first.try_emplace(Key{pos[i].x, pos[i].y, pos[i].z}, uint32_t(i)).first->second;
  return rep;
}

namespace {

// One face's use of an edge, by welded endpoints.
struct EdgeUse {
  uint64_t key;          // (smaller rep, larger rep)
  uint32_t tri, va, vb;  // the face, its vertices at the smaller and the larger rep
};

// Edges by welded endpoints, for those with an endpoint at a shared position (only they can
// join faces that use different vertices): sorted so each edge's faces are adjacent.
std::vector<EdgeUse> shared_edge_uses(const std::vector<glm::uvec3>& tris, const std::vector<uint32_t>& rep,
                                      const std::vector<uint32_t>& copies) {
  size_t shared_uses = 0;
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) shared_uses += copies[rep[t[k]]] > 1 || copies[rep[t[(k + 1) % 3]]] > 1;
  check_allocation(checked_mul(shared_uses, sizeof(EdgeUse)), "the mesh's seam edges");
  std::vector<EdgeUse> uses;
  uses.reserve(shared_uses);
  for (size_t f = 0; f < tris.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      uint32_t a = tris[f][k], b = tris[f][(k + 1) % 3];
      if (copies[rep[a]] == 1 && copies[rep[b]] == 1) continue;
      if (rep[a] == rep[b]) continue;  // two vertices of one face at one point: no edge
      if (rep[a] > rep[b]) std::swap(a, b);
      uses.push_back({(uint64_t(rep[a]) << 32) | rep[b], uint32_t(f), a, b});
    }
  }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.key != y.key ? x.key < y.key : x.tri < y.tri;
  });
  return uses;
}

// Joins the vertices across each edge whose faces' normals differ by less than crease_deg (0:
// never; 180: unless folded).
void join_smooth_edges(const std::vector<EdgeUse>& uses, const std::vector<Vec3>& pos,
                       const std::vector<glm::uvec3>& tris, float crease_deg, Sets& sets) {
  auto face_normal = [&](uint32_t f) {
    const glm::uvec3 t = tris[f];
    return glm::normalize(glm::cross(DVec3(pos[t.y]) - DVec3(pos[t.x]), DVec3(pos[t.z]) - DVec3(pos[t.x])));
  };
  const double min_cos = std::cos(double(std::clamp(crease_deg, 0.0f, 180.0f)) * (std::numbers::pi / 180.0));
  for (size_t i = 0; i + 1 < uses.size(); ++i) {
    // Each face of an edge against the next one (a manifold edge has two; a fin of k faces is
    // joined in its sorted order, linear in k).
    const EdgeUse &x = uses[i], &y = uses[i + 1];
    if (x.key != y.key || (x.va == y.va && x.vb == y.vb)) continue;
    if (glm::dot(face_normal(x.tri), face_normal(y.tri)) > min_cos) {
      sets.join(x.va, y.va);
      sets.join(x.vb, y.vb);
    }
  }
}

// Counts per shared position: joined where a set holds two of its vertices, a crease where its
// vertices fall in more than one set. `size` is each root's member count.
void count_seams(const std::vector<uint32_t>& rep, const std::vector<uint32_t>& copies, Sets& sets,
                 const std::vector<uint32_t>& size, SeamNormals& out) {
  const size_t nv = rep.size();
  std::vector<uint32_t> first_root(nv, ~0u);
  std::vector<uint8_t> joined(nv, 0), crease(nv, 0);
  for (size_t i = 0; i < nv; ++i) {
    const uint32_t p = rep[i];
    if (copies[p] < 2) continue;
    const uint32_t r = sets.find(uint32_t(i));
    if (size[r] > 1) joined[p] = 1;
    if (first_root[p] == ~0u)
      first_root[p] = r;
    else if (first_root[p] != r)
      crease[p] = 1;
  }
  for (size_t i = 0; i < nv; ++i) out.joined += joined[i], out.creases += crease[i];
}

}  // namespace

SeamNormals seam_normals(const std::vector<Vec3>& pos, const std::vector<glm::uvec3>& tris,
                         float crease_deg) {
  const std::vector<DVec3> acc = angle_weighted_sums(pos, tris);
  const size_t nv = pos.size();
  SeamNormals out;
  out.normals.resize(nv);
  const std::vector<uint32_t> rep = weld_positions(pos);
  std::vector<uint32_t> copies(nv, 0);  // per representative: how many vertices hold its position
  for (size_t i = 0; i < nv; ++i) ++copies[rep[i]];
  bool any_shared = false;
  for (size_t i = 0; i < nv && !any_shared; ++i) any_shared = copies[i] > 1;
  if (!any_shared) {  // every position its own vertex: the plain normals, bit for bit
    for (size_t i = 0; i < nv; ++i) out.normals[i] = unit_or_z(acc[i]);
    return out;
  }
  Sets sets(nv);
  join_smooth_edges(shared_edge_uses(tris, rep, copies), pos, tris, crease_deg, sets);
  // Each set's normal from its members' sums, in vertex order (the root is the smallest member).
  std::vector<DVec3> sum(nv);
  std::vector<uint32_t> size(nv, 0);
  for (size_t i = 0; i < nv; ++i) {
    const uint32_t r = sets.find(uint32_t(i));
    sum[r] = size[r]++ == 0 ? acc[i] : sum[r] + acc[i];
  }
  for (size_t i = 0; i < nv; ++i) out.normals[i] = unit_or_z(sum[sets.find(uint32_t(i))]);
  count_seams(rep, copies, sets, size, out);
  return out;
}

std::vector<Vec3> offset_directions(const Mesh& mesh) {
  const size_t nv = mesh.positions.size();
  const std::vector<uint32_t> rep = weld_positions(mesh.positions);
  // Per position: do all its vertices have the same normal (bit for bit)?
  std::vector<uint8_t> differ(nv, 0);
  bool any = false;
  for (size_t i = 0; i < nv; ++i) {
    const Vec3 a = mesh.normals[i], b = mesh.normals[rep[i]];
    if (a.x != b.x || a.y != b.y || a.z != b.z) differ[rep[i]] = 1, any = true;
  }
  if (!any) return mesh.normals;
  const std::vector<DVec3> acc = angle_weighted_sums(mesh.positions, mesh.triangles);
  std::vector<DVec3> sum(nv, DVec3(0));
  for (size_t i = 0; i < nv; ++i)
    if (differ[rep[i]]) sum[rep[i]] += acc[i];
  std::vector<Vec3> out(nv);
  for (size_t i = 0; i < nv; ++i) out[i] = differ[rep[i]] ? unit_or_z(sum[rep[i]]) : mesh.normals[i];
  return out;
}

Mesh finalize_mesh(RawMesh raw, const std::string& file, const MeshOptions& options) {
  const size_t nv = raw.positions.size();
  if (nv == 0) throw InputError(file, "mesh has no vertices");
  for (size_t i = 0; i < nv; ++i) {
    if (!all_finite(raw.positions[i])) {
      throw InputError(file, "vertex " + std::to_string(i + 1) + " has a NaN or infinite coordinate");
    }
  }
  auto check_attr = [&](size_t n, const char* what) {
    if (n != 0 && n != nv) {
      throw InputError(file, std::string(what) + " count (" + std::to_string(n) +
                                 ") differs from the vertex count (" + std::to_string(nv) + ")");
    }
  };
  check_attr(raw.normals.size(), "normal");
  check_attr(raw.uvs.size(), "texture coordinate");
  check_attr(raw.tilts.size(), "tilt");

  Mesh m;
  m.positions = std::move(raw.positions);
  m.uvs = std::move(raw.uvs);
  m.tilts = std::move(raw.tilts);
  for (const Vec2& uv : m.uvs) {
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
      throw InputError(file, "a texture coordinate is NaN or infinite");
  }
  for (Vec3& t : m.tilts) {
    if (!all_finite(t)) throw InputError(file, "a tilt direction is NaN or infinite");
    t = normalize_or(t, Vec3(0), 0.0f);  // zero = "no tilt here": the field falls back to the normal
  }
  size_t tri_estimate = 0;
  for (const auto& f : raw.polygons) tri_estimate += f.size() >= 3 ? f.size() - 2 : 0;
  check_allocation(checked_mul(tri_estimate, sizeof(glm::uvec3)), "the mesh's triangles");
  m.triangles.reserve(tri_estimate);
  for (size_t fi = 0; fi < raw.polygons.size(); ++fi) {
    const auto& f = raw.polygons[fi];
    for (uint32_t idx : f) {
      if (idx >= nv) {
        throw InputError(file, "face " + std::to_string(fi + 1) + " refers to vertex " +
                                   std::to_string(idx + 1) + " but there are only " + std::to_string(nv));
      }
    }
    if (f.size() < 3) {
      ++m.degenerate_dropped;
      continue;
    }
    for (size_t k = 1; k + 1 < f.size(); ++k) {
      const glm::uvec3 t(f[0], f[k], f[k + 1]);
      const Vec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
      const DVec3 cr = glm::cross(DVec3(b) - DVec3(a), DVec3(c) - DVec3(a));
      if (t.x == t.y || t.y == t.z || t.x == t.z || !(glm::length(cr) > 0.0)) {
        ++m.degenerate_dropped;
        continue;
      }
      m.triangles.push_back(t);
    }
  }
  if (m.triangles.empty()) {
    throw InputError(file, m.degenerate_dropped
                               ? "mesh has no non-degenerate faces (" + std::to_string(m.degenerate_dropped) +
                                     " degenerate dropped)"
                               : std::string("mesh has no faces"));
  }
  SeamNormals seams = seam_normals(m.positions, m.triangles, options.crease_deg);
  const std::vector<Vec3>& computed = seams.normals;
  if (!raw.normals.empty()) {
    m.normals_from_file = true;
    m.normals.resize(nv);
    for (size_t i = 0; i < nv; ++i) {
      const Vec3 n = raw.normals[i];
      m.normals[i] = all_finite(n) ? normalize_or(n, computed[i]) : computed[i];
    }
  } else {
    m.seam_positions_joined = seams.joined;
    m.crease_positions = seams.creases;
    m.normals = std::move(seams.normals);
  }
  return m;
}

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}
}  // namespace

Mesh load_mesh(const fs::path& path, const MeshOptions& options) {
  const std::string bytes = read_file(path);
  const std::string file = path.string();
  if (bytes.empty()) throw InputError(file, "file is empty");
  const std::string ext = lower(path.extension().string());
  if (bytes.rfind("ply", 0) == 0) return parse_ply(bytes, file, options);
  if (bytes.rfind("glTF", 0) == 0 || ext == ".gltf" || ext == ".glb") {
    return parse_gltf(bytes, file, path.has_parent_path() ? path.parent_path() : fs::path("."), options);
  }
  if (ext == ".off" || bytes.rfind("OFF", 0) == 0 || bytes.rfind("NOFF", 0) == 0 ||
      bytes.rfind("COFF", 0) == 0) {
    return parse_off(bytes, file, options);
  }
  if (ext == ".obj") return parse_obj(bytes, file, options);
  if (ext == ".ply") return parse_ply(bytes, file, options);
  throw InputError(file, "unknown mesh format '" + ext + "' (expected .obj, .ply, .off, .gltf or .glb)");
}

}  // namespace pelt
