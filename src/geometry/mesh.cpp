#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>

#include <algorithm>
#include <cctype>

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

std::vector<Vec3> angle_weighted_normals(const std::vector<Vec3>& pos, const std::vector<glm::uvec3>& tris) {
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
  std::vector<Vec3> out(pos.size());
  for (size_t i = 0; i < pos.size(); ++i) {
    const double len = glm::length(acc[i]);
    out[i] = len > 0 ? Vec3(acc[i] / len) : Vec3(0, 0, 1);  // isolated vertex: any unit vector
  }
  return out;
}

Mesh finalize_mesh(RawMesh raw, const std::string& file) {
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
  const std::vector<Vec3> computed = angle_weighted_normals(m.positions, m.triangles);
  if (!raw.normals.empty()) {
    m.normals_from_file = true;
    m.normals.resize(nv);
    for (size_t i = 0; i < nv; ++i) {
      const Vec3 n = raw.normals[i];
      m.normals[i] = all_finite(n) ? normalize_or(n, computed[i]) : computed[i];
    }
  } else {
    m.normals = computed;
  }
  return m;
}

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}
}  // namespace

Mesh load_mesh(const fs::path& path) {
  const std::string bytes = read_file(path);
  const std::string file = path.string();
  if (bytes.empty()) throw InputError(file, "file is empty");
  const std::string ext = lower(path.extension().string());
  if (bytes.rfind("ply", 0) == 0) return parse_ply(bytes, file);
  if (bytes.rfind("glTF", 0) == 0 || ext == ".gltf" || ext == ".glb") {
    return parse_gltf(bytes, file, path.has_parent_path() ? path.parent_path() : fs::path("."));
  }
  if (ext == ".off" || bytes.rfind("OFF", 0) == 0 || bytes.rfind("NOFF", 0) == 0 ||
      bytes.rfind("COFF", 0) == 0) {
    return parse_off(bytes, file);
  }
  if (ext == ".obj") return parse_obj(bytes, file);
  if (ext == ".ply") return parse_ply(bytes, file);
  throw InputError(file, "unknown mesh format '" + ext + "' (expected .obj, .ply, .off, .gltf or .glb)");
}

}  // namespace pelt
