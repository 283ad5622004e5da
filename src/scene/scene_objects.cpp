#include <pelt/scene/scene_objects.h>

#include <pelt/core/error.h>
#include <pelt/core/rng.h>
#include <pelt/io/image_io.h>
#include <pelt/sampling/nearest_surface.h>
#include <pelt/strands/tfx.h>

#include <algorithm>
#include <cmath>

namespace pelt {
namespace {

void append_mesh(Mesh& dst, const Mesh& src, bool uvs) {
  const uint32_t base = uint32_t(dst.positions.size());
  dst.positions.insert(dst.positions.end(), src.positions.begin(), src.positions.end());
  dst.normals.insert(dst.normals.end(), src.normals.begin(), src.normals.end());
  if (uvs) {
    if (src.has_uvs())
      dst.uvs.insert(dst.uvs.end(), src.uvs.begin(), src.uvs.end());
    else
      dst.uvs.resize(dst.positions.size(), Vec2(0));
  }
  dst.tilts.insert(dst.tilts.end(), src.tilts.begin(), src.tilts.end());
  for (const glm::uvec3& t : src.triangles) dst.triangles.push_back(t + glm::uvec3(base));
  dst.degenerate_dropped += src.degenerate_dropped;
}

// A map image: data maps (density, length, tilt) as stored, colour maps decoded from sRGB.
UvMap load_map(const SceneDesc& desc, const ObjectDesc& o, const char* name,
               const std::filesystem::path& path) {
  const std::string key = o.key + "maps." + name;
  try {
    UvMap m{std::string(name) == "color" ? read_image(path) : read_image_data(path)};
    return m;
  } catch (const InputError& e) {
    throw InputError(e.file(), e.detail() + " (" + key + " in " + desc.file.string() + ")");
  }
}

void load_maps(const SceneDesc& desc, const ObjectDesc& o, const Mesh& mesh, LoadedObject& lo) {
  if (!o.maps.any()) return;
  if (!mesh.has_uvs())
    throw InputError(desc.file.string(), "maps need a mesh with UVs (" + o.mesh.path.string() + " has none)");
  const MapsDesc& m = o.maps;
  if (!m.density.empty()) lo.density = load_map(desc, o, "density", m.density);
  if (!m.length.empty()) lo.length = load_map(desc, o, "length", m.length);
  if (!m.tilt.empty()) lo.tilt = load_map(desc, o, "tilt", m.tilt);
  if (!m.color.empty()) lo.color = load_map(desc, o, "color", m.color);
  lo.length_max = m.length_max;
}

// The strands' roots, tips and lengths in world space (every stride-th strand; zero-length ones
// are left out and counted: they have no direction).
void load_groom(const ObjectDesc& o, const Mesh& mesh, LoadedObject& lo) {
  lo.groom_file = o.groom.strands.string();
  const StrandSet set = load_tfx(o.groom.strands);
  if (set.points_per_strand < 2) throw InputError(lo.groom_file, "strands need at least 2 points each");
  for (size_t s = 0; s < set.strand_count(); s += size_t(o.groom.stride)) {
    const Vec3* p = set.strand(s);
    float len = 0;
    Vec3 prev = Vec3(o.transform * Vec4(p[0], 1));
    const Vec3 root = prev;
    for (size_t k = 1; k < set.points_per_strand; ++k) {
      const Vec3 q = Vec3(o.transform * Vec4(p[k], 1));
      len += glm::length(q - prev);
      prev = q;
    }
    if (!(len > 1e-6f * mesh.bounds().length()) || glm::length(prev - root) <= 0) {
      ++lo.zero_length;
      continue;
    }
    lo.roots.push_back(root);
    lo.tips.push_back(prev);
    lo.lengths.push_back(len);
  }
  if (lo.roots.empty()) throw InputError(lo.groom_file, "no strand of non-zero length");
  lo.max_distance = o.groom.max_distance * mesh.bounds().length();
}

}  // namespace

Vec3 UvMap::at(Vec2 uv) const {
  const int w = image.width(), h = image.height(), ch = image.channels();
  // Texel centres at (i + 0.5) / w; v up: row 0 is the top of the image (v = 1).
  const float x = uv.x * float(w) - 0.5f, y = (1.0f - uv.y) * float(h) - 0.5f;
  if (!std::isfinite(x) || !std::isfinite(y)) return Vec3(image.pixel(0, 0)[0]);
  const float fx = std::floor(x), fy = std::floor(y);
  auto wrap = [](long long i, int n) { return int(((i % n) + n) % n); };
  Vec3 sum(0);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      const float wgt = (i ? x - fx : 1 - (x - fx)) * (j ? y - fy : 1 - (y - fy));
      const float* p = image.pixel(wrap((long long)fx + i, w), wrap((long long)fy + j, h));
      sum += wgt * (ch >= 3 ? Vec3(p[0], p[1], p[2]) : Vec3(p[0]));
    }
  return sum;
}

void transform_mesh(Mesh& mesh, const Mat4& m) {
  if (m == Mat4(1.0f)) return;
  const Mat3 nm = glm::transpose(glm::inverse(Mat3(m)));
  for (Vec3& p : mesh.positions) p = Vec3(m * Vec4(p, 1));
  for (Vec3& n : mesh.normals) n = normalize_or(nm * n, n);
  for (Vec3& t : mesh.tilts) t = Mat3(m) * t;  // directions move with the mesh
}

SceneObjects load_objects(const SceneDesc& desc) {
  PELT_CHECK(!desc.objects.empty()) << "a scene without objects";
  SceneObjects out;
  std::vector<Mesh> meshes;
  bool uvs = false, tilts = true;
  for (const ObjectDesc& o : desc.objects) {
    meshes.push_back(load_mesh(o.mesh.path, MeshOptions{o.mesh.crease_deg}));
    transform_mesh(meshes.back(), o.transform);
    uvs = uvs || meshes.back().has_uvs();
    tilts = tilts && !meshes.back().tilts.empty();
  }
  // Sampled objects first, then the groomed ones.
  for (int groomed = 0; groomed < 2; ++groomed) {
    for (size_t i = 0; i < desc.objects.size(); ++i) {
      const ObjectDesc& o = desc.objects[i];
      if (o.groom.strands.empty() == bool(groomed)) continue;
      LoadedObject lo;
      lo.index = i;
      lo.mesh_file = o.mesh.path.string();
      lo.first_triangle = uint32_t(out.mesh.triangles.size());
      lo.triangle_count = uint32_t(meshes[i].triangles.size());
      load_maps(desc, o, meshes[i], lo);
      if (groomed) load_groom(o, meshes[i], lo);
      if (desc.objects.size() == 1)
        out.mesh = std::move(meshes[i]);  // as loaded: the single-mesh scene unchanged
      else
        append_mesh(out.mesh, meshes[i], uvs);
      if (!groomed) out.sampled_triangles = uint32_t(out.mesh.triangles.size());
      out.any_maps = out.any_maps || o.maps.any();
      out.any_groom = out.any_groom || groomed;
      out.objects.push_back(std::move(lo));
    }
  }
  if (!tilts) out.mesh.tilts.clear();
  return out;
}

namespace {

// The object a triangle belongs to (objects are in triangle order).
const LoadedObject& object_of(const SceneObjects& so, uint32_t tri) {
  auto it = std::upper_bound(so.objects.begin(), so.objects.end(), tri,
                             [](uint32_t t, const LoadedObject& o) { return t < o.first_triangle; });
  return *(it - 1);
}

// The surface's u direction at a triangle (dP/du, from its uvs), in the tangent plane of n.
Vec3 u_axis(const Mesh& mesh, uint32_t tri, const Vec3& n) {
  const glm::uvec3 t = mesh.triangles[tri];
  const Vec3 e1 = mesh.positions[t[1]] - mesh.positions[t[0]],
             e2 = mesh.positions[t[2]] - mesh.positions[t[0]];
  const Vec2 d1 = mesh.uvs[t[1]] - mesh.uvs[t[0]], d2 = mesh.uvs[t[2]] - mesh.uvs[t[0]];
  const float det = d1.x * d2.y - d2.x * d1.y;
  Vec3 u = std::abs(det) > 1e-20f ? (e1 * d2.y - e2 * d1.y) / det : e1;
  return tangent_axis(u - glm::dot(u, n) * n, n);
}

// A tangent-space direction (r along u, g along n x u, b along n) to world; one pointing into
// the surface is mirrored out of it, none at all gives n.
Vec3 tangent_to_world(const Vec3& c, const Vec3& n, const Vec3& u) {
  const Vec3 d = 2.0f * c - 1.0f;
  Vec3 w = d.x * u + d.y * glm::cross(n, u) + std::abs(d.z) * n;
  return normalize_or(w, n, 1e-8f);
}

// Density (rejection), length (scale; 0 drops), tilt and colour maps at each point's uv.
void apply_maps(const SceneObjects& so, const SamplingDesc& sampling, SurfacePoints& pts) {
  size_t kept = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const LoadedObject& o = object_of(so, pts.triangle[i]);
    const Vec2 uv = pts.uv[i];
    if (o.density) {
      Rng rng(mix64(sampling.seed * 0x9e3779b97f4a7c15ull + i));
      if (rng.uniform() >= o.density->at(uv).x) continue;
    }
    float scale = 1;
    if (o.length) {
      scale = o.length->at(uv).x * o.length_max;
      if (!(scale > 1e-3f)) continue;
    }
    Vec3 tilt = pts.tilt[i];
    if (o.tilt)
      tilt = tangent_to_world(o.tilt->at(uv), pts.normal[i], u_axis(so.mesh, pts.triangle[i], pts.normal[i]));
    const Vec3 tint = o.color ? glm::max(o.color->at(uv), Vec3(0)) : Vec3(1);
    pts.position[kept] = pts.position[i], pts.normal[kept] = pts.normal[i];
    pts.face_normal[kept] = pts.face_normal[i], pts.bary[kept] = pts.bary[i], pts.uv[kept] = uv;
    pts.triangle[kept] = pts.triangle[i], pts.tilt[kept] = tilt;
    pts.scale[kept] = scale, pts.tint[kept] = tint;
    ++kept;
  }
  pts.resize(kept);
  pts.scale.resize(kept), pts.tint.resize(kept);
}

// One point per strand of a groom: its root projected onto the object's nearest triangle.
void add_groom(const SceneObjects& so, const LoadedObject& o, float nominal_length, SurfacePoints& pts) {
  const Mesh& mesh = so.mesh;
  const NearestTriangle nearest(mesh, o.first_triangle, o.triangle_count);
  for (size_t s = 0; s < o.roots.size(); ++s) {
    const NearestTriangle::Hit hit = nearest.find(o.roots[s], o.max_distance);
    if (!(hit.distance <= o.max_distance))
      throw InputError(o.groom_file, "a strand's root (" + std::to_string(s + 1) + " of those kept, at " +
                                         std::to_string(o.roots[s].x) + " " + std::to_string(o.roots[s].y) +
                                         " " + std::to_string(o.roots[s].z) + ") is farther than " +
                                         std::to_string(o.max_distance) + " from " + o.mesh_file +
                                         " (groom.max_distance: does the groom go with this mesh?)");
    const glm::uvec3 t = mesh.triangles[hit.triangle];
    const Vec3 fn = mesh.face_normal(hit.triangle);
    const Vec3 n = normalize_or(
        hit.bary.x * mesh.normals[t[0]] + hit.bary.y * mesh.normals[t[1]] + hit.bary.z * mesh.normals[t[2]],
        fn);
    // The tilt: the root-to-tip chord (a curled strand's overall lean), mirrored out of the
    // surface if it dips into it.
    Vec3 d = glm::normalize(o.tips[s] - o.roots[s]);
    if (glm::dot(d, n) < 0) d -= 2 * glm::dot(d, n) * n;
    pts.position.push_back(hit.point);
    pts.normal.push_back(n);
    pts.face_normal.push_back(fn);
    pts.tilt.push_back(normalize_or(d, n, 1e-8f));
    pts.bary.push_back(hit.bary);
    pts.triangle.push_back(hit.triangle);
    if (pts.has_uv)
      pts.uv.push_back(hit.bary.x * mesh.uvs[t[0]] + hit.bary.y * mesh.uvs[t[1]] +
                       hit.bary.z * mesh.uvs[t[2]]);
    pts.scale.push_back(o.lengths[s] / nominal_length);
    pts.tint.push_back(Vec3(1));
  }
}

}  // namespace

SurfacePoints make_points(const SceneObjects& so, const SamplingDesc& sampling, const TiltDesc& tilt,
                          float nominal_length, const std::string& scene_file, ProgressRange progress) {
  SurfacePoints pts;
  pts.has_uv = so.mesh.has_uvs();
  if (so.sampled_triangles > 0) {
    if (so.sampled_triangles == so.mesh.triangles.size()) {
      pts = sample_surface(so.mesh, sampling, scene_file, progress.part(0, 0.8));
    } else {
      Mesh sampled = so.mesh;  // the groomed objects' triangles are not sampled
      sampled.triangles.resize(so.sampled_triangles);
      pts = sample_surface(sampled, sampling, scene_file, progress.part(0, 0.8));
    }
    compute_tilts(so.mesh, tilt, pts);
  }
  if (!so.any_maps && !so.any_groom) return pts;
  pts.scale.assign(pts.size(), 1.0f);
  pts.tint.assign(pts.size(), Vec3(1));
  if (so.any_maps) apply_maps(so, sampling, pts);
  for (const LoadedObject& o : so.objects)
    if (!o.roots.empty()) add_groom(so, o, nominal_length, pts);
  if (!so.any_maps ||
      std::all_of(pts.tint.begin(), pts.tint.end(), [](const Vec3& c) { return c == Vec3(1); }))
    pts.tint.clear();
  return pts;
}

}  // namespace pelt
