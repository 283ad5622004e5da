// End-to-end tests of the pelt binary: exit codes, messages, outputs.
#include <pelt/io/json_reader.h>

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

TEST(Cli, InfoCountsSeamsAtTheCreaseAngle) {
  const std::string spot = (testing::data_dir() / "meshes/spot_uv.obj").string();
  auto r = run_pelt("info " + spot);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("seams:      277 positions joined, 0 kept split (creases of 60 degrees or more)"),
            std::string::npos)
      << r.out;
  r = run_pelt("info --crease-deg 0 " + spot);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("seams:      0 positions joined, 277 kept split"), std::string::npos) << r.out;
  r = run_pelt("info --crease-deg 200 " + spot);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--crease-deg"), std::string::npos) << r.err;
  // Normals from the file: nothing is computed, so no seam line.
  r = run_pelt("info " + (testing::data_dir() / "meshes/bunny.obj").string());
  EXPECT_EQ(r.out.find("seams:"), std::string::npos);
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

namespace pelt {

TEST(Cli, BenchReportsStagesAsTextAndJson) {
  // Small frames of the default scene's orbit: the JSON has the fields issue 8 names, with the
  // run's settings, and the text has every stage.
  auto r = run_pelt("bench --frames 2 --width 96 --height 80 --threads 2 --json -q");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j.at("width").get<int>(), 96);
  EXPECT_EQ(j.at("height").get<int>(), 80);
  EXPECT_EQ(j.at("threads").get<int>(), 2);
  EXPECT_EQ(j.at("frames").get<int>(), 2);
  EXPECT_EQ(j.at("thresholds").get<int>(), 3);
  EXPECT_GT(j.at("micropolygons").get<int>(), 0);
  const double ms = j.at("ms_per_frame").get<double>(), fps = j.at("fps").get<double>();
  EXPECT_GT(ms, 0);
  EXPECT_NEAR(fps, 1000.0 / ms, 0.01 * fps);
  for (const char* stage : {"build", "surface", "pattern", "composite"}) {
    EXPECT_GE(j.at("stages").at(stage).get<double>(), 0) << stage;
  }
  // The default scene has the bounce and the curved horizon: the orbit again without them.
  EXPECT_GT(j.at("ms_per_frame_bounce_horizon_off").get<double>(), 0);
  EXPECT_GT(j.at("bounce_build_ms").get<double>(), 0);
  // And its key light's fur opacity map: the orbit again without it.
  EXPECT_EQ(j.at("shadows").at("fur_maps").get<int>(), 1);
  EXPECT_GT(j.at("shadows").at("fur_build_ms").get<double>(), 0);
  EXPECT_GT(j.at("shadows").at("ms_per_frame_fur_off").get<double>(), 0);
  r = run_pelt("bench --frames 1 --width 64 --height 64 --threads 1");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* line : {"micropolygon build", "BTF (surface) pass", "pattern pass", "composite", "fps",
                           "total, shadows off", "total, bounce+horizon off"}) {
    EXPECT_NE(r.out.find(line), std::string::npos) << line << " in\n" << r.out;
  }
  r = run_pelt("bench no_such_scene.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no_such_scene.json"), std::string::npos) << r.err;
}

}  // namespace pelt
