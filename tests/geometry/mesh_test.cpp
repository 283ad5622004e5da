#include <pelt/core/error.h>
#include <pelt/geometry/mesh.h>

#include <gtest/gtest.h>

#include "input_error.h"
#include "testing.h"

namespace pelt {
namespace {

std::string obj_error(const std::string& text) {
  return testing::input_error([&] { parse_obj(text, "m.obj"); });
}

std::string off_error(const std::string& text) {
  return testing::input_error([&] { parse_off(text, "m.off"); });
}

// A unit square in the z = 0 plane as two triangles, with uvs, plus a degenerate face.
const char* kSquareObj = R"(# square
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3 4/4
f 1/1 2/2 2/2
)";

}  // namespace

TEST(Obj, ReadsPolygonsUvsAndCountsDegenerates) {
  const Mesh m = parse_obj(kSquareObj, "m.obj");
  EXPECT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.degenerate_dropped, 1u);
  ASSERT_TRUE(m.has_uvs());
  EXPECT_FLOAT_EQ(m.uvs[2].x, 1.0f);
  EXPECT_NEAR(m.surface_area(), 1.0, 1e-9);
  for (const Vec3& n : m.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  EXPECT_FALSE(m.normals_from_file);
}

TEST(Obj, NegativeIndicesAndFileNormalsAveraged) {
  const Mesh m = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf -3//1 -2//1 -1//1\n", "m.obj");
  EXPECT_EQ(m.triangles.size(), 1u);
  EXPECT_TRUE(m.normals_from_file);
  EXPECT_NEAR(m.normals[0].z, 1.0f, 1e-6f);
}

TEST(Obj, ErrorsNameFileAndLine) {
  EXPECT_EQ(obj_error("v 0 0 0\nv 1 0 0\nf 1 2 7\n"),
            "m.obj: line 3: vertex index 7 is out of range (2 defined so far)");
  EXPECT_EQ(obj_error("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            "m.obj: vertex 1 has a NaN or infinite coordinate");
  EXPECT_EQ(obj_error("v 0 0 inf\n"), "m.obj: mesh has no faces");
  EXPECT_EQ(obj_error("# nothing\n"), "m.obj: mesh has no vertices");
  EXPECT_EQ(obj_error("v 0 0\nf 1 1 1\n"), "m.obj: line 1: expected a vertex z, got ''");
  EXPECT_EQ(obj_error("v 0 0 x\n"), "m.obj: line 1: expected a vertex z, got 'x'");
  EXPECT_EQ(obj_error("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
            "m.obj: mesh has no non-degenerate faces (1 degenerate dropped)");
  EXPECT_EQ(obj_error("v 0 0 0\nf 1/a 1 1\n"), "m.obj: line 2: malformed face corner '1/a'");
}

TEST(Normals, AngleWeightedAtACubeCorner) {
  // Three faces of a cube meet at the origin; their angles there are all 90°, so the normal is
  // the normalised sum of the face normals regardless of how the faces are triangulated.
  const Mesh m = parse_obj(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\n"
      "f 1 4 3\nf 1 3 2\n"  // z = 0 face (normal -z), split in two at the corner
      "f 1 2 6 5\n"         // y = 0 face (normal -y)
      "f 1 5 7 4\n",        // x = 0 face (normal -x)
      "m.obj");
  const Vec3 n = m.normals[0];
  EXPECT_NEAR(n.x, -1 / std::sqrt(3.0f), 1e-5f);
  EXPECT_NEAR(n.y, -1 / std::sqrt(3.0f), 1e-5f);
  EXPECT_NEAR(n.z, -1 / std::sqrt(3.0f), 1e-5f);
}

TEST(Off, ReadsAndRejects) {
  const Mesh m = parse_off("OFF\n# comment\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", "m.off");
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(off_error("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
            "m.off: line 6: face 1 refers to vertex 3 but there are only 3 (indices start at 0)");
  EXPECT_EQ(off_error("OFX\n"), "m.off: line 1: expected an OFF header, got 'OFX'");
  EXPECT_EQ(off_error("OFF\n3 1 0\n0 0 0\n1 0\n"), "m.off: line 5: expected a vertex z, got ''");
  EXPECT_NE(off_error("OFF\n999999999 1 0\n0 0 0\n").find("larger than the file can hold"),
            std::string::npos);
}

TEST(LoadMesh, BundledMeshesLoad) {
  const Mesh bunny = load_mesh(testing::data_dir() / "meshes/bunny.obj");
  EXPECT_EQ(bunny.triangles.size(), 6598u);
  EXPECT_GT(bunny.surface_area(), 0.0);
  const Mesh spot = load_mesh(testing::data_dir() / "meshes/spot_uv.obj");
  EXPECT_TRUE(spot.has_uvs());
}

TEST(LoadMesh, FileErrors) {
  testing::TempDir tmp;
  testing::write_text(tmp / "a.stl", "solid");
  testing::write_text(tmp / "e.obj", "");
  EXPECT_THROW(load_mesh(tmp / "a.stl"), InputError);
  try {
    load_mesh(tmp / "e.obj");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (tmp / "e.obj").string() + ": file is empty");
  }
}

}  // namespace pelt
