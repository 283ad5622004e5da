// Differential test of pelt's hand-written mesh readers (OBJ, PLY, OFF, glTF) against assimp, a
// test-only dependency (built only when CMake finds it; scripts/test.sh requires it). Every
// bundled mesh, the seam meshes and the fuzz corpora's valid files are read by both; the two must
// agree on the triangle count, the surface area, the bounds, and on the set of corners (position,
// uv where the file has them, normal where the file has them). The corpus files assimp cannot
// read, and those pelt refuses on purpose, are listed below with the reason.
//
// assimp post-processing: aiProcess_Triangulate (pelt fans polygons; assimp may cut a quad along
// the other diagonal, so corners are compared as sets and areas as sums), aiProcess_PreTransform-
// Vertices (glTF node transforms, as pelt applies them) and aiProcess_ValidateDataStructure. Not
// used: JoinIdenticalVertices (assimp keeps one vertex per corner, so nothing is joined that pelt
// keeps apart), GenNormals / GenSmoothNormals (only normals the file holds are compared: pelt's
// seam-joined angle-weighted normals have no assimp counterpart), FlipUVs (both readers give uvs
// with OBJ's bottom-left origin: assimp and pelt both turn glTF's v over), FindDegenerates (pelt
// drops zero-area faces and counts them; assimp keeps them, so its count is pelt's plus those).
#include <pelt/core/error.h>
#include <pelt/geometry/mesh.h>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "seam_meshes.h"
#include "testing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace pelt {
namespace {

namespace fs = std::filesystem;

constexpr unsigned kAssimpFlags =
    aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_ValidateDataStructure;

struct Corner {
  Vec3 p{0}, n{0};
  Vec2 uv{0};
};
using Tri = std::array<Corner, 3>;

struct Soup {
  std::vector<Tri> tris;
  bool has_uvs = false, has_normals = false;
};

double area(const Tri& t) {
  return 0.5 * glm::length(glm::cross(glm::dvec3(t[1].p - t[0].p), glm::dvec3(t[2].p - t[0].p)));
}

// assimp's reading: every triangle of every mesh, in the scene's (pre-transformed) space.
bool assimp_soup(const fs::path& path, Soup& soup, std::string& error) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), kAssimpFlags);
  if (!scene || !scene->mRootNode || scene->mNumMeshes == 0) {
    error = scene ? "no meshes" : importer.GetErrorString();
    return false;
  }
  soup.has_uvs = soup.has_normals = true;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    soup.has_uvs = soup.has_uvs && mesh->HasTextureCoords(0);
    soup.has_normals = soup.has_normals && mesh->HasNormals();
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: pelt reads faces only
      Tri t;
      for (int k = 0; k < 3; ++k) {
        const unsigned i = face.mIndices[k];
        const aiVector3D& p = mesh->mVertices[i];
        t[size_t(k)].p = Vec3(p.x, p.y, p.z);
        if (mesh->HasNormals()) {
          const aiVector3D& n = mesh->mNormals[i];
          t[size_t(k)].n = Vec3(n.x, n.y, n.z);
        }
        if (mesh->HasTextureCoords(0)) {
          const aiVector3D& uv = mesh->mTextureCoords[0][i];
          t[size_t(k)].uv = Vec2(uv.x, uv.y);
        }
      }
      soup.tris.push_back(t);
    }
  }
  return true;
}

Soup pelt_soup(const Mesh& mesh) {
  Soup soup;
  soup.has_uvs = mesh.has_uvs();
  soup.has_normals = mesh.normals_from_file;
  for (const glm::uvec3& tri : mesh.triangles) {
    Tri t;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = tri[k];
      t[size_t(k)].p = mesh.positions[v];
      t[size_t(k)].n = mesh.normals[v];
      if (soup.has_uvs) t[size_t(k)].uv = mesh.uvs[v];
    }
    soup.tris.push_back(t);
  }
  return soup;
}

// Corners sorted by x, looked up within a tolerance.
class CornerSet {
 public:
  CornerSet(const std::vector<Tri>& tris, bool uvs, bool normals, float tol)
      : uvs_(uvs), normals_(normals), tol_(tol) {
    for (const Tri& t : tris)
      for (const Corner& c : t) corners_.push_back(c);
    std::sort(corners_.begin(), corners_.end(),
              [](const Corner& a, const Corner& b) { return a.p.x < b.p.x; });
  }
  bool contains(const Corner& c) const {
    auto it = std::lower_bound(corners_.begin(), corners_.end(), c.p.x - tol_,
                               [](const Corner& a, float x) { return a.p.x < x; });
    for (; it != corners_.end() && it->p.x <= c.p.x + tol_; ++it) {
      if (glm::length(it->p - c.p) > tol_) continue;
      if (uvs_ && glm::length(it->uv - c.uv) > 1e-5f) continue;
      if (normals_ && !same_direction(it->n, c.n)) continue;
      return true;
    }
    return false;
  }

 private:
  static bool same_direction(const Vec3& a, const Vec3& b) {
    const float la = glm::length(a), lb = glm::length(b);
    if (!(la > 1e-6f) || !(lb > 1e-6f)) return true;  // pelt replaces a zero normal by a computed one
    return glm::dot(a / la, b / lb) > 0.9999f;
  }
  std::vector<Corner> corners_;
  bool uvs_, normals_;
  float tol_;
};

// How many corners of `a`'s triangles (zero-area ones skipped) are missing from `b`.
size_t missing_corners(const Soup& a, const CornerSet& b, float tol, std::string* first) {
  size_t missing = 0;
  for (const Tri& t : a.tris) {
    if (area(t) <= double(tol) * tol * 1e-6) continue;
    for (const Corner& c : t) {
      if (b.contains(c)) continue;
      if (missing++ == 0 && first) {
        *first = "(" + std::to_string(c.p.x) + ", " + std::to_string(c.p.y) + ", " + std::to_string(c.p.z) +
                 ") uv (" + std::to_string(c.uv.x) + ", " + std::to_string(c.uv.y) + ")";
      }
    }
  }
  return missing;
}

Bounds soup_bounds(const Soup& s) {
  Bounds b;
  for (const Tri& t : s.tris)
    for (const Corner& c : t) b.extend(c.p);
  return b;
}

double soup_area(const Soup& s) {
  double a = 0;
  for (const Tri& t : s.tris) a += area(t);
  return a;
}

// pelt's OBJ reader welds corners by (position, uv) and sums the normals the file gives them
// (src/geometry/obj.cpp), so a file with one normal per face gets smooth vertex normals; assimp
// keeps each corner's own. Averaging assimp's corners the same way makes them comparable.
void average_obj_normals(Soup& s) {
  std::map<std::array<float, 5>, Vec3> sum;
  auto key = [](const Corner& c) { return std::array<float, 5>{c.p.x, c.p.y, c.p.z, c.uv.x, c.uv.y}; };
  for (const Tri& t : s.tris)
    for (const Corner& c : t) sum[key(c)] += c.n;
  for (Tri& t : s.tris)
    for (Corner& c : t) c.n = sum[key(c)];
}

void compare(const fs::path& path) {
  SCOPED_TRACE(path.string());
  const Mesh mesh = load_mesh(path);
  Soup theirs;
  std::string error;
  ASSERT_TRUE(assimp_soup(path, theirs, error)) << "assimp refuses a file pelt reads: " << error;
  if (path.extension() == ".obj") average_obj_normals(theirs);
  if (!mesh.tilts.empty() && !mesh.has_uvs()) {
    // assimp's PLY reader takes `tx` and `ty` for texture coordinates (its aliases of u, v);
    // pelt reads `tx ty tz` as per-vertex tilt directions (mesh.h), so there are no uvs to compare.
    theirs.has_uvs = false;
  }
  const Soup ours = pelt_soup(mesh);
  EXPECT_EQ(theirs.tris.size(), ours.tris.size() + mesh.degenerate_dropped) << "triangle count";
  EXPECT_EQ(theirs.has_uvs, ours.has_uvs) << "uvs present";
  EXPECT_EQ(theirs.has_normals, ours.has_normals) << "normals present";
  // 1e-4 of the model's size: assimp composes glTF node transforms in single precision (pelt in
  // double), which moves triangle.gltf's rotated corners by 1e-5 of its size.
  const float tol = 1e-4f * std::max(1.0f, mesh.bounds().length());
  const Bounds a = soup_bounds(ours), b = soup_bounds(theirs);
  EXPECT_LE(glm::length(a.min - b.min) + glm::length(a.max - b.max), 2 * tol) << "bounds";
  const double ours_area = soup_area(ours), their_area = soup_area(theirs);
  EXPECT_NEAR(their_area, ours_area, 1e-4 * ours_area) << "surface area";  // (see tol)
  const bool uvs = ours.has_uvs && theirs.has_uvs, normals = ours.has_normals && theirs.has_normals;
  std::string first;
  EXPECT_EQ(missing_corners(ours, CornerSet(theirs.tris, uvs, normals, tol), tol, &first), 0u)
      << "pelt's corners that assimp lacks, the first " << first;
  first.clear();
  EXPECT_EQ(missing_corners(theirs, CornerSet(ours.tris, uvs, normals, tol), tol, &first), 0u)
      << "assimp's corners that pelt lacks, the first " << first;
}

std::vector<fs::path> files_in(const fs::path& dir, const std::set<std::string>& exts) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && exts.count(e.path().extension().string())) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

const std::set<std::string> kMeshExts{".obj", ".ply", ".off", ".gltf", ".glb"};

TEST(AssimpDifferential, BundledMeshes) {
  const auto files = files_in(testing::data_dir() / "meshes", kMeshExts);
  ASSERT_GE(files.size(), 9u);
  for (const fs::path& f : files) compare(f);
  compare(testing::test_data_dir() / "tilt_grid.ply");
}

// Corpus files that assimp 5.2 refuses although they are valid, and why; a patched copy, where
// one makes assimp read the same geometry, is compared instead.
struct AssimpRefusal {
  const char* why;
  const char* patch_from = nullptr;  // replace this text of the file...
  const char* patch_to = nullptr;    // ...by this one for assimp
};
const std::map<std::string, AssimpRefusal> kAssimpRefusesValid{
    {"obj/tet_mixed.obj", {"a 4-component v (x y z w) and a 1-component vt, both allowed by the OBJ spec"}},
    {"off/st.off", {"the whole STOFF file on one line (OFF is whitespace-separated); its OFF reader fails"}},
    {"gltf/strip_matrix.gltf",
     {"no `scene`/`scenes` (optional in glTF 2.0): assimp draws nothing, pelt draws every root node",
      "{\"asset\"", "{\"scene\": 0, \"scenes\": [{\"nodes\": [0]}], \"asset\""}},
};

// Corpus files pelt refuses on purpose (seeds for its error paths), which assimp reads.
const std::map<std::string, std::string> kPeltRefuses{
    {"obj/negative.obj", "a face uses normal -1 before any vn line: a relative index must point back"},
};

TEST(AssimpDifferential, FuzzCorporaValidFiles) {
  testing::TempDir tmp;
  size_t compared = 0;
  for (const char* format : {"obj", "ply", "off", "gltf"}) {
    for (const fs::path& f : files_in(fs::path(PELT_SOURCE_DIR) / "fuzz/corpus" / format, kMeshExts)) {
      const std::string key = std::string(format) + "/" + f.filename().string();
      SCOPED_TRACE(key);
      if (kPeltRefuses.count(key)) {
        EXPECT_THROW(load_mesh(f), InputError);
        continue;
      }
      const auto refusal = kAssimpRefusesValid.find(key);
      if (refusal == kAssimpRefusesValid.end()) {
        compare(f);
        ++compared;
        continue;
      }
      Soup unused;
      std::string error;
      EXPECT_FALSE(assimp_soup(f, unused, error)) << "assimp now reads it: drop it from the list";
      EXPECT_NO_THROW(load_mesh(f));
      if (!refusal->second.patch_from) continue;
      std::string text = testing::read_text(f);
      const size_t at = text.find(refusal->second.patch_from);
      ASSERT_NE(at, std::string::npos);
      text.replace(at, std::string(refusal->second.patch_from).size(), refusal->second.patch_to);
      testing::write_text(tmp / f.filename().string(), text);
      compare(tmp / f.filename().string());
      ++compared;
    }
  }
  EXPECT_GE(compared, 11u);
}

TEST(AssimpDifferential, SeamMeshes) {
  testing::TempDir tmp;
  const std::vector<std::pair<std::string, std::string>> meshes{
      {"sphere_uv.obj", testing::uv_sphere_obj(6, 8, true)},
      {"sphere.obj", testing::uv_sphere_obj(6, 8, false)},
      {"sphere_repeat.off", testing::uv_sphere_off(6, 8, true)},
      {"sphere.off", testing::uv_sphere_off(6, 8, false)},
      {"cube_uv.obj", testing::uv_cube_obj()},
  };
  for (const auto& [name, text] : meshes) {
    testing::write_text(tmp / name, text);
    compare(tmp / name);
  }
}

}  // namespace
}  // namespace pelt
