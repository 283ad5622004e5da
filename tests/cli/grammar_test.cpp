// The command line's one grammar (issue 16): -q and -v everywhere, defaults in --help, usage
// lines from the top, suggestions for misspelt names, --version's features, outputs checked
// before the work and never replaced by accident, and progress per stage.
#include <gtest/gtest.h>

#include "testing.h"

#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace pelt {
namespace {

using testing::run_pelt;

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

// Every subcommand, as typed after `pelt`.
const std::vector<std::string> kCommands = {
    "info",         "render",    "view",       "sample",           "bench",
    "unit",         "unit info", "unit synth", "unit from-photos", "unit sheet",
    "unit compare", "btf",       "btf import", "btf synth",        "btf info",
    "btf eval",     "btf table", "btf disc",   "btf compare",      "strands",
    "strands info"};

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(Grammar, VersionListsTheBuildsFeatures) {
  const auto r = run_pelt("--version");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("pelt 0.", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\nfeatures: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("OpenGL backend"), std::string::npos) << r.out;  // "OpenGL backend" or "no OpenGL ..."
  EXPECT_NE(r.out.find("viewer"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", SIMD "), std::string::npos) << r.out;
}

TEST(Grammar, EverySubcommandTakesQuietAndVerboseAndShowsItsUsageFromTheTop) {
  for (const std::string& c : kCommands) {
    const auto r = run_pelt(c + " --help");
    ASSERT_EQ(r.status, 0) << c << "\n" << r.err;
    EXPECT_NE(r.out.find("Usage: pelt " + c + " "), std::string::npos) << c << "\n" << r.out;
    EXPECT_NE(r.out.find("-q,--quiet"), std::string::npos) << c << "\n" << r.out;
    EXPECT_NE(r.out.find("-v,--verbose"), std::string::npos) << c << "\n" << r.out;
    EXPECT_NE(r.out.find("--memory-limit"), std::string::npos) << c << "\n" << r.out;
    EXPECT_EQ(r.out.find("{false}"), std::string::npos) << c << "\n" << r.out;
    EXPECT_EQ(r.out.find("{true}"), std::string::npos) << c << "\n" << r.out;
  }
  // A usage error prints the failing subcommand's usage named from the top.
  const auto r = run_pelt("unit sheet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("Usage: pelt unit sheet [OPTIONS] DIR..."), std::string::npos) << r.err;
}

TEST(Grammar, QuietAndVerboseWork) {
  const std::string bunny = q(testing::data_dir() / "meshes/bunny.obj");
  auto r = run_pelt("info " + bunny + " -v");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(
      r.err.find("pelt: read " + fs::weakly_canonical(testing::data_dir() / "meshes/bunny.obj").string()),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("worker threads, memory limit "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pelt: done in "), std::string::npos) << r.err;
  r = run_pelt("-v info " + bunny + " -q");  // before the subcommand, with -q: still verbose
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("pelt: read "), std::string::npos) << r.err;
  r = run_pelt("info " + bunny);
  EXPECT_EQ(r.err, "");
  r = run_pelt("unit info " + q(testing::data_dir() / "units/fur") + " -q -v");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("unit.json"), std::string::npos) << r.err;
}

TEST(Grammar, HelpShowsEveryDefault) {
  auto r = run_pelt("render --help");
  EXPECT_NE(r.out.find("=pelt.png"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("=cpu"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("=0"), std::string::npos) << r.out;  // --threads
  // The two synthesis commands: --preset defaulted the same way, with the same words.
  for (const char* c : {"unit synth", "btf synth"}) {
    r = run_pelt(std::string(c) + " --help");
    EXPECT_NE(r.out.find("--preset TEXT:{fur,carpet,towel}=fur"), std::string::npos) << c << "\n" << r.out;
    EXPECT_NE(r.out.find("--force"), std::string::npos) << c << "\n" << r.out;
  }
  r = run_pelt("btf synth --help");
  EXPECT_NE(r.out.find("=64"), std::string::npos) << r.out;    // --size
  EXPECT_NE(r.out.find("=half"), std::string::npos) << r.out;  // --precision
  r = run_pelt("unit synth --help");
  EXPECT_NE(r.out.find("[160,130,90,40,10]"), std::string::npos) << r.out;
  r = run_pelt("btf disc --help");
  EXPECT_NE(r.out.find("=45,0"), std::string::npos) << r.out;
  r = run_pelt("bench --help");
  EXPECT_NE(r.out.find("=30"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("=1024"), std::string::npos) << r.out;
}

TEST(Grammar, MisspeltNamesGetTheNearest) {
  auto r = run_pelt("rnder");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("(did you mean 'render'?)"), std::string::npos) << r.err;
  r = run_pelt("render --widht 10");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("(did you mean '--width'?)"), std::string::npos) << r.err;
  r = run_pelt("btf synth --lowpas 2 -o x.pbtf");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("(did you mean '--lowpass'?)"), std::string::npos) << r.err;
}

TEST(Grammar, ViewWithoutADisplaySaysSo) {
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  const std::string saved_wayland = wayland ? wayland : "";
  ::unsetenv("DISPLAY");
  ::unsetenv("WAYLAND_DISPLAY");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_pelt("view --frames 1");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (display) ::setenv("DISPLAY", saved.c_str(), 1);
  if (wayland) ::setenv("WAYLAND_DISPLAY", saved_wayland.c_str(), 1);
  if (r.err.find("built without the viewer") != std::string::npos) GTEST_SKIP() << r.err;
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(r.err.rfind("pelt: error: DISPLAY: not set, so there is no display to open a window on", 0), 0u)
      << r.err;
  EXPECT_EQ(r.err.find("OpenGL"), std::string::npos) << r.err;
  EXPECT_LT(s, 5.0) << "the display is checked before the scene is loaded";
}

TEST(Grammar, OutputsAreCheckedBeforeTheWork) {
  testing::TempDir tmp;
  // btf synth at its default --size takes seconds; a bad output path fails before any of it:
  // no progress line was started, only the error.
  const auto t0 = std::chrono::steady_clock::now();
  auto r = run_pelt("btf synth -o /nonexistent/x.pbtf");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: /nonexistent/x.pbtf: its folder does not exist\n");
  EXPECT_LT(s, 3.0);
  // The extension is the format.
  r = run_pelt("btf synth -o " + q(tmp / "out.txt"));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "pelt: error: " + (tmp / "out.txt").string() + ": unknown output format '.txt' (use .pbtf)\n");
  r = run_pelt("btf synth -o " + q(tmp / "out"));
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "out").string() + ": has no file extension (use .pbtf)\n");
  r = run_pelt("btf table " + q(testing::data_dir() / "btf/fur.pbtf") + " -o " + q(tmp / "t.jpg"));
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "t.jpg").string() +
                       ": unknown output format '.jpg' (use .png or .exr)\n");
  r = run_pelt("sample -o " + q(tmp / "p.txt"));
  EXPECT_EQ(r.err,
            "pelt: error: " + (tmp / "p.txt").string() + ": unknown output format '.txt' (use .ply)\n");
  // An input named as the output, refused before reading it.
  testing::write_text(tmp / "set.zip", "not yet read");
  r = run_pelt("btf import " + q(tmp / "set.zip") + " -o " + q(tmp / "set.zip"));
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "set.zip").string() +
                       ": refusing to write an output over an input file\n");
  EXPECT_EQ(testing::read_text(tmp / "set.zip"), "not yet read");
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()), 1);
}

TEST(Grammar, DataIsReplacedOnlyWithForce) {
  testing::TempDir tmp;
  // A .pbtf from a 2-light x 1-view set of tiny PNGs (the unit's images), then others over it.
  fs::create_directory(tmp / "set");
  fs::copy_file(testing::data_dir() / "units/fur/view00_t160.png", tmp / "set/tl000 pl000 tv000 pv000.png");
  fs::copy_file(testing::data_dir() / "units/fur/view01_t130.png", tmp / "set/tl045 pl000 tv000 pv000.png");
  const std::string btf = q(tmp / "b.pbtf");
  auto r = run_pelt("btf import -q " + q(tmp / "set") + " -o " + btf);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string first = testing::read_text(tmp / "b.pbtf");
  const std::string refused = "pelt: error: " + (tmp / "b.pbtf").string() +
                              ": exists; refusing to replace it (--force replaces it)\n";
  for (const std::string& c :
       {"btf import -q " + q(tmp / "set") + " --lowpass 2", std::string("btf synth -q")}) {
    r = run_pelt(c + " -o " + btf);
    EXPECT_EQ(r.status, 2) << c;
    EXPECT_EQ(r.err, refused) << c;
    EXPECT_TRUE(testing::read_text(tmp / "b.pbtf") == first) << c;
  }
  r = run_pelt("btf import -q " + q(tmp / "set") + " --lowpass 2 --force -o " + btf);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(testing::read_text(tmp / "b.pbtf") == first);

  // Units: an existing unit is refused without --force, replaced with it.
  const std::string unit = "unit synth -q --size 16 --supersampling 1 -o " + q(tmp / "u");
  r = run_pelt(unit + " --angles 90");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_pelt(unit + " --angles 90");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "pelt: error: " + (tmp / "u").string() +
                       ": is an existing material unit; refusing to replace it (--force replaces it)\n");
  EXPECT_TRUE(fs::exists(tmp / "u/view00_t090.png"));
  r = run_pelt(unit + " --force --angles 40");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "u/view00_t040.png"));
  EXPECT_FALSE(fs::exists(tmp / "u/view00_t090.png"));
  // from-photos, and an empty folder (nothing to lose) is fine without --force.
  const std::string lemur = q(testing::data_dir() / "photos/lemur.png");
  r = run_pelt("unit from-photos -q " + lemur + " --angles 90 --size 16 -o " + q(tmp / "u"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is an existing material unit; refusing to replace it"), std::string::npos) << r.err;
  fs::create_directory(tmp / "empty");
  r = run_pelt("unit from-photos -q " + lemur + " --angles 90 --size 16 -o " + q(tmp / "empty"));
  EXPECT_EQ(r.status, 0) << r.err;
}

TEST(Grammar, BundledDataIsNeverReplacedByAccident) {
  const fs::path fur = testing::data_dir() / "btf/fur.pbtf";
  const std::string before = testing::read_text(fur);
  auto r = run_pelt("btf synth -o " + q(fur));
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "pelt: error: " + fur.string() + ": exists; refusing to replace it (--force replaces it)\n");
  EXPECT_TRUE(testing::read_text(fur) == before);
  const fs::path unit = testing::data_dir() / "units/fur";
  const std::string json = testing::read_text(unit / "unit.json");
  r = run_pelt("unit synth --size 16 --angles 90 -o " + q(unit));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is an existing material unit; refusing to replace it (--force replaces it)"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(testing::read_text(unit / "unit.json") == json);
}

TEST(Grammar, RenderReportsEachStage) {
  testing::TempDir tmp;
  fs::copy(testing::data_dir() / "units/fur", tmp / "fur", fs::copy_options::recursive);
  testing::write_text(tmp / "scene.json", "{\"mesh\": \"" +
                                              (testing::data_dir() / "meshes/sphere.obj").string() +
                                              "\", \"unit\": {\"path\": \"fur\"}, \"btf\": {\"path\": \"" +
                                              (testing::data_dir() / "btf/fur.pbtf").string() +
                                              "\"}, \"sampling\": {\"count\": 300}, "
                                              "\"image\": {\"width\": 48, \"height\": 48}}");
  auto r = run_pelt("render " + q(tmp / "scene.json") + " -o " + q(tmp / "r.png") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  // Not a terminal: one line per stage.
  for (const char* stage : {"loading the mesh sphere.obj: done in ", "loading the unit fur: done in ",
                            "loading the BTF fur.pbtf: done in ", "sampling 300 points: done in ",
                            "rendering the frame (48x48, cpu): done in "}) {
    EXPECT_EQ(count(r.err, stage), 1u) << stage << " in\n" << r.err;
  }
  EXPECT_EQ(count(r.err, "\n"), 5u) << r.err;
  EXPECT_NE(r.out.find("pelt: wrote"), std::string::npos) << r.out;
  r = run_pelt("render -q " + q(tmp / "scene.json") + " -o " + q(tmp / "r.png") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
}

TEST(Grammar, SampleProgressCoversTheWholeRun) {
  testing::TempDir tmp;
  const fs::path scene = tmp / "scene.json";
  testing::write_text(scene, "{\"mesh\": \"" + (testing::data_dir() / "meshes/bunny.obj").string() +
                                 "\", \"sampling\": {\"count\": 20000}}");
  const auto r = run_pelt("sample " + q(scene) + " -o " + q(tmp / "p.ply") + " --threads 2");
  ASSERT_EQ(r.status, 0) << r.err;
  // One bar from the start: tenths from the first phase (drawing the candidates) on to the
  // file, then one closing line.
  const std::string label = "sampling 20000 points (blue_noise): ";
  size_t tenths = 0;
  for (int t = 0; t <= 100; t += 10) tenths += count(r.err, label + std::to_string(t) + "% (");
  EXPECT_GE(tenths, 6u) << r.err;
  EXPECT_EQ(count(r.err, label + "0% ("), 1u) << r.err;
  EXPECT_EQ(count(r.err, label + "100% (1000/1000)"), 1u) << r.err;
  EXPECT_EQ(count(r.err, label + "done in "), 1u) << r.err;
  EXPECT_EQ(count(r.err, "\n"), tenths + 1) << r.err;  // nothing else: no second bar for a phase
}

}  // namespace
}  // namespace pelt
