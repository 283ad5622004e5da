// The PLY point cloud: header, binary little-endian records, ASCII round trip, atomic writing.
#include <pelt/core/error.h>
#include <pelt/io/atomic_file.h>
#include <pelt/sampling/point_ply.h>
#include <pelt/sampling/tilt.h>

#include <gtest/gtest.h>

#include "stats_helpers.h"
#include "testing.h"

#include <cstring>
#include <sstream>

namespace pelt {
namespace {

SurfacePoints some_points(size_t n) {
  const Mesh mesh = testing::load_data_mesh("bunny.obj");
  SamplingDesc d;
  d.count = int64_t(n);
  SurfacePoints p = sample_surface(mesh, d);
  TiltDesc t;
  t.mode = TiltMode::Toward;
  t.jitter_deg = 10;
  compute_tilts(mesh, t, p);
  return p;
}

const char* kHeaderTail =
    "element vertex 257\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property float tx\nproperty float ty\nproperty float tz\n"
    "end_header\n";

TEST(PointPly, BinaryLittleEndianRecords) {
  const SurfacePoints p = some_points(257);
  const std::string bytes = encode_points_ply(p, PlyEncoding::BinaryLittleEndian, "made\nby a test");
  const std::string header =
      std::string("ply\nformat binary_little_endian 1.0\ncomment made by a test\n") + kHeaderTail;
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  ASSERT_EQ(bytes.size(), header.size() + 257 * 36);
  for (size_t i = 0; i < p.size(); ++i) {
    float rec[9];
    std::memcpy(rec, bytes.data() + header.size() + i * 36, 36);  // this machine is little-endian
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(rec[c], p.position[i][c]);
      EXPECT_EQ(rec[3 + c], p.normal[i][c]);
      EXPECT_EQ(rec[6 + c], p.tilt[i][c]);
    }
  }
}

TEST(PointPly, AsciiRoundTripsExactly) {
  const SurfacePoints p = some_points(257);
  const std::string text = encode_points_ply(p, PlyEncoding::Ascii);
  const std::string header = std::string("ply\nformat ascii 1.0\n") + kHeaderTail;
  ASSERT_EQ(text.substr(0, header.size()), header);
  std::istringstream in(text.substr(header.size()));
  for (size_t i = 0; i < p.size(); ++i) {
    float v[9];
    for (float& x : v) ASSERT_TRUE(in >> x);
    EXPECT_EQ(Vec3(v[0], v[1], v[2]), p.position[i]);
    EXPECT_EQ(Vec3(v[3], v[4], v[5]), p.normal[i]);
    EXPECT_EQ(Vec3(v[6], v[7], v[8]), p.tilt[i]);
  }
  std::string rest;
  EXPECT_FALSE(in >> rest);
}

TEST(PointPly, WritesAtomicallyAndNeverOverAnInput) {
  testing::TempDir tmp;
  const SurfacePoints p = some_points(10);
  write_points_ply(tmp / "a.ply", p, PlyEncoding::BinaryLittleEndian);
  EXPECT_EQ(testing::read_text(tmp / "a.ply"), encode_points_ply(p, PlyEncoding::BinaryLittleEndian));
  EXPECT_THROW(write_points_ply(tmp / "missing" / "a.ply", p, PlyEncoding::Ascii), InputError);
  testing::write_text(tmp / "in.ply", "x");
  note_input(tmp / "in.ply");
  EXPECT_THROW(write_points_ply(tmp / "in.ply", p, PlyEncoding::Ascii), InputError);
  EXPECT_EQ(testing::read_text(tmp / "in.ply"), "x");
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(tmp.path())) ++files;
  EXPECT_EQ(files, 2u);  // no temporary left behind
}

}  // namespace
}  // namespace pelt
