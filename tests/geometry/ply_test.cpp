// PLY loader: ascii and both binary encodings, skipped elements and properties, tilts, and the
// message for each kind of malformed file.
#include <pelt/core/error.h>
#include <pelt/geometry/mesh.h>

#include <gtest/gtest.h>

#include <bit>
#include <cstring>

#include "input_error.h"
#include "testing.h"

namespace pelt {
namespace {

std::string ply_error(const std::string& bytes) {
  return testing::input_error([&] { parse_ply(bytes, "m.ply"); });
}

// The header shared by the three encodings of the same mesh: a unit square as a quad plus one
// triangle over it, a vertex list property and an unknown element with a list, both to skip.
std::string header(const char* format) {
  return std::string("ply\r\nformat ") + format +
         " 1.0\r\n"
         "comment made by hand\n"
         "obj_info nothing\n"
         "element vertex 5\n"
         "property float x\nproperty float y\nproperty double z\n"
         "property list uchar int weights\n"  // skipped
         "property float nx\nproperty float ny\nproperty float nz\n"
         "property float s\nproperty float t\n"
         "property uchar red\n"  // skipped, never a tilt
         "property float tx\nproperty float ty\nproperty float tz\n"
         "element face 3\n"
         "property uchar flags\n"  // skipped, before the indices
         "property list uchar uint vertex_indices\n"
         "element material 2\n"  // skipped element with a list
         "property list ushort short values\n"
         "property int id\n"
         "end_header\n";
}

struct Vert {
  float x, y;
  double z;
  std::vector<int32_t> weights;
  float n[3], st[2];
  uint8_t red;
  float t[3];
};
const Vert kVerts[5] = {
    {0, 0, 0, {}, {0, 0, 1}, {0, 0}, 10, {2, 0, 0}},
    {1, 0, 0, {7, 8}, {0, 0, 1}, {1, 0}, 20, {0, 3, 0}},
    {1, 1, 0, {1}, {0, 0, 2}, {1, 1}, 30, {0, 0, 0}},
    {0, 1, 0, {}, {0, 0, 1}, {0, 1}, 40, {1, 1, 0}},
    {2, 2, 0, {5, 5, 5}, {0, 0, 1}, {0.5f, 0.5f}, 50, {0, 0, 1}},
};
const std::vector<std::vector<uint32_t>> kFaces = {{0, 1, 2, 3}, {1, 4, 2}, {0, 0, 1}};

std::string ascii_ply() {
  std::string s = header("ascii");
  for (const Vert& v : kVerts) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%g %g %g %zu", v.x, v.y, v.z, v.weights.size());
    s += buf;
    for (int32_t w : v.weights) {
      s += ' ';
      s += std::to_string(w);
    }
    std::snprintf(buf, sizeof buf, " %g %g %g %g %g %u %g %g %g\r\n", v.n[0], v.n[1], v.n[2], v.st[0],
                  v.st[1], unsigned(v.red), v.t[0], v.t[1], v.t[2]);
    s += buf;
  }
  for (const auto& f : kFaces) {
    s += "1 ";
    s += std::to_string(f.size());
    for (uint32_t i : f) {
      s += ' ';
      s += std::to_string(i);
    }
    s += "\n";
  }
  s += "2 -1 4 17\n0 9\n";
  return s;
}

// Appends values in one byte order.
struct Bytes {
  bool big = false;
  std::string s;
  template <class T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big == (std::endian::native == std::endian::little)) std::reverse(b, b + sizeof(T));
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
  }
};

std::string binary_ply(bool big) {
  Bytes b;
  b.big = big;
  b.s = header(big ? "binary_big_endian" : "binary_little_endian");
  for (const Vert& v : kVerts) {
    b.put(v.x), b.put(v.y), b.put(v.z);
    b.put(uint8_t(v.weights.size()));
    for (int32_t w : v.weights) b.put(w);
    for (float f : v.n) b.put(f);
    for (float f : v.st) b.put(f);
    b.put(v.red);
    for (float f : v.t) b.put(f);
  }
  for (const auto& f : kFaces) {
    b.put(uint8_t(1)), b.put(uint8_t(f.size()));
    for (uint32_t i : f) b.put(i);
  }
  b.put(uint16_t(2)), b.put(int16_t(-1)), b.put(int16_t(4)), b.put(int32_t(17));
  b.put(uint16_t(0)), b.put(int32_t(9));
  return b.s;
}

void expect_reference_mesh(const Mesh& m) {
  ASSERT_EQ(m.positions.size(), 5u);
  EXPECT_EQ(m.triangles.size(), 3u);  // the quad as two triangles and the triangle
  EXPECT_EQ(m.degenerate_dropped, 1u);
  EXPECT_EQ(m.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(m.triangles[1], glm::uvec3(0, 2, 3));
  EXPECT_EQ(m.triangles[2], glm::uvec3(1, 4, 2));
  EXPECT_FLOAT_EQ(m.positions[4].x, 2.0f);
  EXPECT_TRUE(m.normals_from_file);
  EXPECT_FLOAT_EQ(m.normals[2].z, 1.0f);  // normalised
  ASSERT_TRUE(m.has_uvs());
  EXPECT_FLOAT_EQ(m.uvs[4].x, 0.5f);
  EXPECT_FLOAT_EQ(m.uvs[3].y, 1.0f);
  ASSERT_EQ(m.tilts.size(), 5u);
  EXPECT_EQ(m.tilts[0], Vec3(1, 0, 0));  // normalised
  EXPECT_EQ(m.tilts[1], Vec3(0, 1, 0));
  EXPECT_EQ(m.tilts[2], Vec3(0, 0, 0));  // zero stays zero: "no tilt here"
  EXPECT_NEAR(m.tilts[3].x, std::sqrt(0.5f), 1e-6f);
  EXPECT_NEAR(m.surface_area(), 1.5, 1e-9);
}

const char* kTriHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::string binary_triangle(const std::string& face_part) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\n" +
      face_part + "end_header\n";
  Bytes b;
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float f : v) b.put(f);
  return s + b.s;
}

}  // namespace

TEST(Ply, AsciiReadsEverythingAndSkipsTheRest) {
  expect_reference_mesh(parse_ply(ascii_ply(), "m.ply"));
}

TEST(Ply, BinaryLittleEndian) {
  expect_reference_mesh(parse_ply(binary_ply(false), "m.ply"));
}

TEST(Ply, BinaryBigEndian) {
  expect_reference_mesh(parse_ply(binary_ply(true), "m.ply"));
}

TEST(Ply, IntegerCoordinatesVertexIndexAndTrailingBinaryBytes) {
  std::string s =
      "ply\nformat binary_big_endian 1.0\nelement edge 3\nproperty int a\nproperty short b\n"
      "element vertex 3\nproperty short x\nproperty uchar y\nproperty char z\nproperty float u\nproperty "
      "float v\n"
      "element face 1\nproperty list int ushort vertex_index\nend_header\n";
  Bytes b;
  b.big = true;
  for (int i = 0; i < 3; ++i)
    b.put(int32_t(i)), b.put(int16_t(i));  // the skipped element, before the vertices
  b.put(int16_t(-2)), b.put(uint8_t(0)), b.put(int8_t(-1)), b.put(0.0f), b.put(0.0f);
  b.put(int16_t(2)), b.put(uint8_t(0)), b.put(int8_t(-1)), b.put(1.0f), b.put(0.0f);
  b.put(int16_t(0)), b.put(uint8_t(200)), b.put(int8_t(-1)), b.put(0.0f), b.put(1.0f);
  b.put(int32_t(3)), b.put(uint16_t(0)), b.put(uint16_t(1)), b.put(uint16_t(2));
  const Mesh m = parse_ply(s + b.s + "\n\n", "m.ply");
  EXPECT_EQ(m.positions[2], Vec3(0, 200, -1));
  EXPECT_EQ(m.triangles.size(), 1u);
  EXPECT_TRUE(m.tilts.empty());
  EXPECT_FALSE(m.normals_from_file);
  EXPECT_FLOAT_EQ(m.uvs[1].x, 1.0f);
  EXPECT_NEAR(m.surface_area(), 400.0, 1e-9);
}

TEST(Ply, ElementWithoutPropertiesTakesNoData) {
  const std::string s =
      std::string(kTriHeader)
          .replace(std::string(kTriHeader).find("element face"), 0, "element nothing 999999999999\n");
  const Mesh m = parse_ply(s + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "m.ply");
  EXPECT_EQ(m.triangles.size(), 1u);
}

TEST(Ply, HeaderErrors) {
  EXPECT_EQ(ply_error("plyx\nformat ascii 1.0\nend_header\n"),
            "m.ply: line 1: not a PLY file (the first line is 'plyx', expected 'ply')");
  EXPECT_EQ(ply_error("ply"), "m.ply: not a PLY file (no header)");
  EXPECT_EQ(ply_error("ply\nformat binary_middle_endian 1.0\n"),
            "m.ply: line 2: unknown format 'binary_middle_endian' (expected ascii, binary_little_endian or "
            "binary_big_endian)");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex 3\nproperty flt x\nend_header\n"),
            "m.ply: line 4: unknown property type 'flt'");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"),
            "m.ply: the PLY header has no end_header line");
  EXPECT_EQ(ply_error("ply\nelement vertex 3\nend_header\n"), "m.ply: the PLY header has no format line");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
            "m.ply: line 3: a property before any element");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"),
            "m.ply: line 3: expected the count of element vertex, got '-3'");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nvertices 3\nend_header\n"),
            "m.ply: line 3: unknown header line 'vertices 3'");
  EXPECT_EQ(
      ply_error(
          "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n"),
      "m.ply: line 4: the count type of list vertex_indices must be an integer type, got 'float'");
  EXPECT_EQ(
      ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nend_header\n"),
      "m.ply: line 5: element vertex has two properties named 'x'");
  EXPECT_EQ(
      ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n"),
      "m.ply: element vertex has no property z (positions need x, y and z)");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nend_header\n"),
            "m.ply: element vertex has no property x (positions need x, y and z)");
  EXPECT_EQ(
      ply_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float "
                "z\nproperty float tx\nproperty float tz\nend_header\n"),
      "m.ply: element vertex has no property ty (tilts need tx, ty and tz)");
  EXPECT_EQ(ply_error("ply\nformat ascii 1.0\nelement face 1\nproperty int x\nend_header\n"),
            "m.ply: the PLY header has no element vertex");
  EXPECT_EQ(ply_error(std::string(kTriHeader)
                          .replace(std::string(kTriHeader).find("list uchar int vertex_indices"), 29,
                                   "int vertex_indices")),
            "m.ply: element face: property vertex_indices is not a list");
  EXPECT_EQ(
      ply_error(
          std::string(kTriHeader).replace(std::string(kTriHeader).find("vertex_indices"), 14, "corners")),
      "m.ply: element face has no property vertex_indices");
}

TEST(Ply, DataErrors) {
  const std::string h = kTriHeader;
  EXPECT_EQ(ply_error(h + "0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n"),
            "m.ply: line 11: element vertex 2 of 3, property y: expected a number, got 'abc'");
  EXPECT_EQ(
      ply_error(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
      "m.ply: line 13: element face 1 of 1: vertex index 3 is out of range (3 vertices, indices start at 0)");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"),
            "m.ply: line 13: element face 1 of 1: vertex index -1 is out of range (3 vertices, indices start "
            "at 0)");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n"),
            "m.ply: line 13: element face 1 of 1, property vertex_indices: 300 is out of range for uchar");
  EXPECT_EQ(
      ply_error(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n"),
      "m.ply: line 13: element face 1 of 1, property vertex_indices: expected an integer (int), got '1.5'");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 nan\n0 1 0\n3 0 1 2\n"),
            "m.ply: vertex 2 has a NaN or infinite coordinate");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 1e300\n0 1 0\n3 0 1 2\n"),
            "m.ply: vertex 2 has a NaN or infinite coordinate");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n"),
            "m.ply: file ends inside element face 1 of 1 (property vertex_indices)");
  EXPECT_EQ(ply_error(h + "0.0000 0.0000 0.0000\n1.0000 0.0000 0.0000\n0.0000 1.0000"),
            "m.ply: file ends inside element vertex 3 of 3 (property z)");
  EXPECT_EQ(
      ply_error(h + "0 0 0\n1 0 0\n0 1"),
      "m.ply: element vertex: 3 entries need at least 18 bytes but only 15 remain (is the file cut short, or "
      "the count wrong?)");
  EXPECT_EQ(ply_error(std::string(h).replace(h.find("vertex 3"), 8, "vertex 1000000000") + "0 0 0\n"),
            "m.ply: element vertex: 1000000000 entries need at least 6000000000 bytes but only 6 remain (is "
            "the file "
            "cut short, or the count wrong?)");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n7\n"),
            "m.ply: line 14: more data after the last element ('7'); do the header's element counts match "
            "the data?");
  EXPECT_EQ(ply_error(h + "0 0 0\n1 0 0\n0 1 0\n3 0 0 0\n"),
            "m.ply: mesh has no non-degenerate faces (1 degenerate dropped)");

  // Binary: truncation, huge counts and lists, negative list lengths.
  const std::string tri = binary_triangle("property list uchar int vertex_indices\n");
  Bytes face;
  face.put(uint8_t(3)), face.put(int32_t(0)), face.put(int32_t(1)), face.put(int32_t(2));
  EXPECT_EQ(parse_ply(tri + face.s, "m.ply").triangles.size(), 1u);
  EXPECT_EQ(ply_error(tri + face.s.substr(0, 9)),
            "m.ply: file ends inside element face 1 of 1 (property vertex_indices)");
  EXPECT_EQ(ply_error(tri.substr(0, tri.size() - 2)),
            "m.ply: file ends inside element vertex 3 of 3 (property z)");
  Bytes bad;
  bad.put(uint8_t(3)), bad.put(int32_t(0)), bad.put(int32_t(7)), bad.put(int32_t(2));
  EXPECT_EQ(ply_error(tri + bad.s),
            "m.ply: element face 1 of 1: vertex index 7 is out of range (3 vertices, indices start at 0)");
  Bytes huge;
  huge.put(uint32_t(1000000000)), huge.put(int32_t(0));
  EXPECT_EQ(ply_error(binary_triangle("property list uint int vertex_indices\n") + huge.s),
            "m.ply: file ends inside element face 1 of 1 (property vertex_indices)");
  Bytes neg;
  neg.put(int8_t(-2));
  EXPECT_EQ(ply_error(binary_triangle("property list char int vertex_indices\n") + neg.s),
            "m.ply: element face 1 of 1, property vertex_indices: list has a negative length (-2)");
  std::string big_count = tri;
  big_count.replace(big_count.find("vertex 3"), 8, "vertex 1000000000");
  EXPECT_EQ(ply_error(big_count + face.s),
            "m.ply: file ends inside element vertex 5 of 1000000000 (property x)");
  std::string skipped = tri;
  skipped.replace(skipped.find("end_header"), 0, "element edge 5\nproperty int a\n");
  EXPECT_EQ(ply_error(skipped + face.s + std::string(9, '\0')),
            "m.ply: file ends inside element edge 3 of 5");
}

TEST(Ply, LoadMeshAndPeltInfoOnTheTiltExample) {
  const auto path = testing::test_data_dir() / "tilt_grid.ply";
  const Mesh m = load_mesh(path);
  EXPECT_EQ(m.positions.size(), 9u);
  EXPECT_EQ(m.triangles.size(), 8u);
  ASSERT_EQ(m.tilts.size(), 9u);
  for (const Vec3& t : m.tilts) {
    EXPECT_NEAR(t.x, std::cos(radians(30)), 1e-5f);
    EXPECT_NEAR(t.z, std::sin(radians(30)), 1e-5f);
  }
  auto r = testing::run_pelt("info " + path.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("vertices:   9\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("faces:      8 triangles\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("area:       4\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tilts:      per vertex, from the file\n"), std::string::npos) << r.out;

  testing::TempDir tmp;
  const std::string tri = binary_triangle("property list uchar int vertex_indices\n");
  testing::write_text(tmp / "bad.ply", tri.substr(0, tri.size() - 8));
  r = testing::run_pelt("info " + (tmp / "bad.ply").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "bad.ply").string() +
                       ": file ends inside element vertex 3 of 3 (property y)\n");
}

}  // namespace pelt
