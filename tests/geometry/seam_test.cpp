// Normals across uv seams: vertices a loader splits at one position share a normal unless the
// faces there meet at a real crease (MeshOptions::crease_deg).
#include <pelt/geometry/mesh.h>

#include <gtest/gtest.h>

#include "seam_meshes.h"
#include "testing.h"

#include <cstring>
#include <map>

namespace pelt {
namespace {

// The largest angle (degrees) between the normal of a vertex of `a` and that of the vertex of
// `b` at the same position; every position of `a` must be in `b`.
double max_normal_angle(const Mesh& a, const Mesh& b) {
  std::map<std::tuple<float, float, float>, Vec3> by_position;
  for (size_t i = 0; i < b.positions.size(); ++i) {
    const Vec3 p = b.positions[i];
    by_position[{p.x, p.y, p.z}] = b.normals[i];
  }
  double worst = 0;
  for (size_t i = 0; i < a.positions.size(); ++i) {
    const Vec3 p = a.positions[i];
    const auto it = by_position.find({p.x, p.y, p.z});
    EXPECT_NE(it, by_position.end()) << "vertex " << i << " has no partner";
    if (it == by_position.end()) continue;
    // From the chord (exact for tiny angles, where an acos of a float dot product is not).
    const double chord = glm::length(DVec3(a.normals[i]) - DVec3(it->second));
    worst = std::max(worst, 2.0 * std::asin(std::min(1.0, 0.5 * chord)) * 180.0 / 3.14159265358979);
  }
  return worst;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

}  // namespace

TEST(Seams, UvSphereNormalsMatchTheSphereWithoutUvs) {
  const Mesh seamed = parse_obj(testing::uv_sphere_obj(12, 24, true), "uv.obj");
  const Mesh plain = parse_obj(testing::uv_sphere_obj(12, 24, false), "plain.obj");
  ASSERT_TRUE(seamed.has_uvs());
  ASSERT_FALSE(plain.has_uvs());
  // The seam meridian (11 interior rings) is doubled and each pole is one vertex per segment.
  EXPECT_EQ(plain.positions.size(), 2u + 11u * 24u);
  EXPECT_EQ(seamed.positions.size(), 2u * 24u + 11u * 25u);
  EXPECT_EQ(seamed.seam_positions_joined, 11u + 2u);
  EXPECT_EQ(seamed.crease_positions, 0u);
  EXPECT_EQ(plain.seam_positions_joined, 0u);
  EXPECT_LT(max_normal_angle(seamed, plain), 1e-4);
  // Kept apart (the old per-vertex normals), the seam shows: half fans tilt the normals apart.
  const Mesh split = parse_obj(testing::uv_sphere_obj(12, 24, true), "uv.obj", MeshOptions{0.0f});
  EXPECT_EQ(split.seam_positions_joined, 0u);
  EXPECT_EQ(split.crease_positions, 13u);
  EXPECT_GT(max_normal_angle(split, plain), 5.0);
}

TEST(Seams, RepeatedPositionsInAFileAreJoinedToo) {
  // OFF has no uvs: here the file itself repeats the seam's positions, as PLY and glTF exports do.
  const Mesh seamed = parse_off(testing::uv_sphere_off(10, 16, true), "uv.off");
  const Mesh plain = parse_off(testing::uv_sphere_off(10, 16, false), "plain.off");
  EXPECT_GT(seamed.positions.size(), plain.positions.size());
  EXPECT_EQ(seamed.seam_positions_joined, 9u + 2u);
  EXPECT_LT(max_normal_angle(seamed, plain), 1e-4);
}

TEST(Seams, CubeKeepsItsCreasesUpToTheThreshold) {
  const std::string cube = testing::uv_cube_obj();
  const Mesh m = parse_obj(cube, "cube.obj");
  EXPECT_EQ(m.positions.size(), 24u);
  EXPECT_EQ(m.seam_positions_joined, 0u);
  EXPECT_EQ(m.crease_positions, 8u);
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 fn = m.face_normal(t);
    for (int k = 0; k < 3; ++k) EXPECT_GT(glm::dot(m.normals[m.triangles[t][k]], fn), 1.0f - 1e-6f);
  }
  // The threshold is strict: 90° edges stay creases at 90 and are joined just above.
  EXPECT_EQ(parse_obj(cube, "cube.obj", MeshOptions{90.0f}).crease_positions, 8u);
  const Mesh round = parse_obj(cube, "cube.obj", MeshOptions{90.5f});
  EXPECT_EQ(round.crease_positions, 0u);
  EXPECT_EQ(round.seam_positions_joined, 8u);
  for (size_t i = 0; i < round.positions.size(); ++i) {
    const Vec3 diagonal = glm::normalize(round.positions[i] - Vec3(0.5f));
    EXPECT_GT(glm::dot(round.normals[i], diagonal), 1.0f - 1e-6f) << i;
  }
}

TEST(Seams, FileNormalsAreKept) {
  // Two triangles folded at 90° along a shared edge, split there by their uvs, with the file's
  // own normals: they are used as given (not joined, not counted).
  const Mesh m = parse_obj(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvt 0.5 0.5\nvt 0.25 0.25\n"
      "vn 0 0 1\nvn 0 1 0\n"
      "f 1/1/1 2/2/1 3/3/1\nf 1/4/2 4/5/2 2/2/2\n",
      "fold.obj", MeshOptions{180.0f});
  EXPECT_TRUE(m.normals_from_file);
  EXPECT_EQ(m.seam_positions_joined, 0u);
  ASSERT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(m.normals[0], Vec3(0, 0, 1));
  EXPECT_EQ(m.normals[3], Vec3(0, 1, 0));  // vertex 1 again, with the second face's uv
}

TEST(Seams, MeshesWithoutRepeatedPositionsAreUnchanged) {
  // Bit for bit the plain angle-weighted normals, whatever the threshold: nothing to join.
  for (const char* name : {"torus.obj", "cat.obj"}) {
    const Mesh m = load_mesh(testing::data_dir() / "meshes" / name);
    EXPECT_TRUE(same_bits(m.normals, angle_weighted_normals(m.positions, m.triangles))) << name;
    EXPECT_TRUE(same_bits(offset_directions(m), m.normals)) << name;
    EXPECT_EQ(m.seam_positions_joined + m.crease_positions, 0u) << name;
  }
}

TEST(Seams, WeldsBitEqualPositionsWithSignedZeros) {
  const std::vector<uint32_t> rep =
      weld_positions({Vec3(0, 1, 2), Vec3(-0.0f, 1, 2), Vec3(0, 1, 2.0000002f), Vec3(0, 1, 2)});
  EXPECT_EQ(rep, (std::vector<uint32_t>{0, 0, 2, 0}));
}

TEST(Seams, OffsetDirectionsAgreeAtEveryPosition) {
  // The seamed sphere's vertices at one position already share a normal; the cube's keep three,
  // and are pushed along the mitre between them, so an offset cube stays closed.
  for (const Mesh& m : {parse_obj(testing::uv_sphere_obj(12, 24, true), "uv.obj"),
                        parse_obj(testing::uv_sphere_obj(12, 24, true), "uv.obj", MeshOptions{0.0f}),
                        parse_obj(testing::uv_cube_obj(), "cube.obj")}) {
    const std::vector<Vec3> d = offset_directions(m);
    const std::vector<uint32_t> rep = weld_positions(m.positions);
    for (size_t i = 0; i < d.size(); ++i) {
      EXPECT_EQ(d[i], d[rep[i]]) << i;
      EXPECT_NEAR(glm::length(d[i]), 1.0f, 1e-6f);
    }
  }
  const Mesh cube = parse_obj(testing::uv_cube_obj(), "cube.obj");
  const std::vector<Vec3> d = offset_directions(cube);
  for (size_t i = 0; i < d.size(); ++i)
    EXPECT_GT(glm::dot(d[i], glm::normalize(cube.positions[i] - Vec3(0.5f))), 1.0f - 1e-6f) << i;
  // Where all vertices at a position agree, the direction is their normal itself.
  const Mesh sphere = parse_obj(testing::uv_sphere_obj(12, 24, true), "uv.obj");
  EXPECT_TRUE(same_bits(offset_directions(sphere), sphere.normals));
}

}  // namespace pelt
