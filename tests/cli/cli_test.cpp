// End-to-end tests of the pelt binary: exit codes, messages, outputs.
#include <gtest/gtest.h>

#include "testing.h"

namespace pelt {

using testing::run_pelt;

TEST(Cli, VersionAndHelp) {
  auto r = run_pelt("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("pelt 0."), std::string::npos);
  r = run_pelt("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("info"), std::string::npos);
  r = run_pelt("info --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("MESH"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwoWithUsage) {
  auto r = run_pelt("");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("Usage"), std::string::npos);
  r = run_pelt("info");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("MESH is required"), std::string::npos);
  r = run_pelt("info --frobnicate x");
  EXPECT_EQ(r.status, 2);
  r = run_pelt("nosuchcommand");
  EXPECT_EQ(r.status, 2);
}

TEST(Cli, InfoPrintsMeshFacts) {
  const auto r = run_pelt("info " + (testing::data_dir() / "meshes/bunny.obj").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("vertices:   3301"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("faces:      6598 triangles"), std::string::npos);
  EXPECT_NE(r.out.find("uvs:        no"), std::string::npos);
  EXPECT_NE(r.out.find("degenerate: 0 faces dropped"), std::string::npos);
}

TEST(Cli, BadMeshIsExitTwoNamingTheFile) {
  testing::TempDir tmp;
  testing::write_text(tmp / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  const auto r = run_pelt("info " + (tmp / "bad.obj").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "bad.obj").string() +
                       ": line 2: vertex index 2 is out of range (1 defined so far)\n");
}

}  // namespace pelt
