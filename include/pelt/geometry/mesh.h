#pragma once
// Triangle meshes. A Mesh is an indexed triangle list with per-vertex attributes; every attribute
// array is either empty or has one entry per position. Invariants after load_mesh()/finalize():
// at least one triangle, all indices in range, no degenerate (zero-area) triangle, all positions
// finite, `normals` filled with unit vectors (from the file, or angle-weighted when absent).
//
// Seams. A loader makes one vertex per distinct (position, uv) pair (and glTF and PLY files may
// repeat positions of their own), so one point of the surface can be several vertices. Computed
// normals do not stop at such a split: the vertices at one position (bit for bit, +0 = -0) share
// one angle-weighted normal over all their faces that are connected across shared edges whose two
// faces meet at less than MeshOptions::crease_deg; a sharper edge is a real crease and keeps the
// normals apart. A vertex that the file shares between faces is never split (one index, one normal),
// so a mesh whose positions are all distinct gets exactly the plain angle-weighted normals.

#include <pelt/core/math.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace pelt {

struct Bounds {
  Vec3 min{std::numeric_limits<float>::max()};
  Vec3 max{-std::numeric_limits<float>::max()};
  void extend(const Vec3& p) { min = glm::min(min, p), max = glm::max(max, p); }
  Vec3 center() const { return 0.5f * (min + max); }
  Vec3 extent() const { return max - min; }
  // The "full length of the model" used to size micropolygons (§5): the largest extent.
  float length() const { return std::max({extent().x, extent().y, extent().z}); }
  float radius() const { return 0.5f * glm::length(extent()); }
};

// How loaders complete a mesh (scene key mesh.crease_deg).
struct MeshOptions {
  // Vertices at one position are joined across an edge whose faces' normals differ by less than
  // this (degrees). 0 keeps every split the file has; 180 joins all but exactly folded edges.
  float crease_deg = 60.0f;
};

struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;  // unit, per vertex
  std::vector<Vec2> uvs;      // per vertex; empty when the file has none
  std::vector<Vec3> tilts;    // per-vertex tilt directions from the file (PLY tx ty tz); may be empty
  std::vector<glm::uvec3> triangles;

  bool normals_from_file = false;
  size_t degenerate_dropped = 0;  // faces dropped for zero area or repeated vertices
  // Positions held by several vertices (computed normals only; 0 when the file has normals):
  size_t seam_positions_joined = 0;  // where some of those vertices were given one normal
  size_t crease_positions = 0;       // where the vertices keep more than one normal (a crease)

  Bounds bounds() const;
  double surface_area() const;
  Vec3 face_normal(size_t tri) const;  // unit, from the winding (counter-clockwise = front)
  double triangle_area(size_t tri) const;
  bool has_uvs() const { return !uvs.empty(); }
};

// Raw mesh data as a loader reads it, before validation.
struct RawMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;                    // optional, per vertex
  std::vector<Vec2> uvs;                        // optional, per vertex
  std::vector<Vec3> tilts;                      // optional, per vertex
  std::vector<std::vector<uint32_t>> polygons;  // faces as vertex index lists (triangulated as fans)
};

// Validates and completes a raw mesh: refuses NaN/Inf positions, out-of-range indices, empty
// meshes (InputError naming `file`); drops and counts degenerate faces; computes angle-weighted
// normals where the file has none; normalises given normals (falling back to computed ones where
// a given normal is zero or not finite). Normals are joined across seams as described above.
Mesh finalize_mesh(RawMesh raw, const std::string& file, const MeshOptions& options = {});

// Angle-weighted vertex normals (Thürmer & Wüthrich 1998), per vertex index.
std::vector<Vec3> angle_weighted_normals(const std::vector<Vec3>& positions,
                                         const std::vector<glm::uvec3>& tris);

// Angle-weighted normals joined across seams (see the top of this file), with the counts for
// Mesh::seam_positions_joined and Mesh::crease_positions.
struct SeamNormals {
  std::vector<Vec3> normals;
  size_t joined = 0, creases = 0;
};
SeamNormals seam_normals(const std::vector<Vec3>& positions, const std::vector<glm::uvec3>& tris,
                         float crease_deg);

// For each vertex, which vertex first holds its position (bit for bit, +0 = -0): v itself for
// the first or only one.
std::vector<uint32_t> weld_positions(const std::vector<Vec3>& positions);

// One unit direction per vertex along which a surface pushed out (or in) stays closed: the
// vertex's normal where all vertices at its position have the same normal, else the angle-weighted
// normal over every face around the position (at a crease the mitre between its sides). Equal to
// `normals` on a mesh without repeated positions.
std::vector<Vec3> offset_directions(const Mesh& mesh);

// Loads OBJ, PLY (ASCII and binary), OFF or glTF (.gltf, .glb), chosen by the file's content and
// extension. Throws InputError naming the file and the place (line, element) that is wrong.
Mesh load_mesh(const std::filesystem::path& path, const MeshOptions& options = {});

// Parsers from memory, one per format (used by load_mesh and the fuzzers).
Mesh parse_obj(const std::string& bytes, const std::string& file, const MeshOptions& options = {});
Mesh parse_off(const std::string& bytes, const std::string& file, const MeshOptions& options = {});
Mesh parse_ply(const std::string& bytes, const std::string& file, const MeshOptions& options = {});
Mesh parse_gltf(const std::string& bytes, const std::string& file, const std::filesystem::path& base_dir,
                const MeshOptions& options = {});

}  // namespace pelt
