// End-to-end: every command that writes refuses an output path that is one of its inputs (the
// input survives byte for byte, the message says why), and a failed run leaves no output and no
// temporary file behind.

#include <gtest/gtest.h>

#include "testing.h"

#include <filesystem>
#include <set>
#include <string>

namespace fs = std::filesystem;
using namespace pelt;
namespace pt = pelt::testing;

namespace {

std::string q(const fs::path& p) {
  return pelt::testing::shell_quote(p.string());
}

// Everything in `dir`, names only (hidden temporaries included).
std::string listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    names.insert(fs::relative(e.path(), dir).string());
  std::string s;
  for (const std::string& n : names) s += " " + n;
  return s;
}

// Runs `args`, which must fail with exit 2 and `message` in stderr, leaving `input` as it was and
// `dir` holding exactly `expected_listing`.
void expect_refused(const std::string& args, const fs::path& input, const std::string& message,
                    const fs::path& dir, const std::string& expected_listing) {
  const std::string before = pt::read_text(input);
  const auto r = pt::run_pelt(args);
  EXPECT_EQ(r.status, 2) << "pelt " << args << "\n" << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << "pelt " << args << "\n" << r.err;
  EXPECT_TRUE(pt::read_text(input) == before) << input << " changed";
  EXPECT_EQ(listing(dir), expected_listing) << "pelt " << args;
}

void copy_unit(const fs::path& to) {
  fs::copy(pt::data_dir() / "units/fur", to, fs::copy_options::recursive);
}

}  // namespace

TEST(Outputs, UnitSheetRefusesToOverwriteAnInputImage) {
  pt::TempDir tmp;
  copy_unit(tmp / "fur");
  const std::string before = listing(tmp.path());
  const fs::path img = tmp / "fur/view02_t090.png";
  expect_refused("unit sheet " + q(tmp / "fur") + " -o " + q(img), img,
                 "pelt: error: " + img.string() + ": refusing to write an output over an input file",
                 tmp.path(), before);
}

TEST(Outputs, UnitSheetOfABadUnitWritesNothing) {
  pt::TempDir tmp;
  copy_unit(tmp / "fur");
  pt::write_text(tmp / "fur/view03_t040.png", "not a png");
  const std::string before = listing(tmp.path());
  expect_refused("unit sheet " + q(tmp / "fur") + " -o " + q(tmp / "sheet.png"), tmp / "fur/unit.json",
                 "view03_t040.png: not a readable PNG/JPEG image", tmp.path(), before);
}

TEST(Outputs, UnitSynthRefusesToReplaceAFolderThatIsNotAUnit) {
  pt::TempDir tmp;
  fs::create_directory(tmp / "photos");
  pt::write_text(tmp / "photos/keep.txt", "precious");
  expect_refused("unit synth --size 16 --angles 90 -o " + q(tmp / "photos"), tmp / "photos/keep.txt",
                 "exists and is not a material unit folder (no unit.json); refusing to replace it",
                 tmp.path(), " photos photos/keep.txt");
}

TEST(Outputs, BtfCommandsRefuseToOverwriteTheirInputs) {
  pt::TempDir tmp;
  // A complete 2-light x 1-view set of tiny PNGs, made with pelt itself: the unit's images.
  fs::create_directory(tmp / "set");
  fs::copy_file(pt::data_dir() / "units/fur/view00_t160.png", tmp / "set/tl000 pl000 tv000 pv000.png");
  fs::copy_file(pt::data_dir() / "units/fur/view01_t130.png", tmp / "set/tl045 pl000 tv000 pv000.png");
  const fs::path img = tmp / "set/tl045 pl000 tv000 pv000.png";
  std::string before = listing(tmp.path());
  // One of the set's images as the output: refused before the import, by its extension.
  expect_refused("btf import -q " + q(tmp / "set") + " -o " + q(img), img,
                 "pelt: error: " + img.string() + ": unknown output format '.png' (use .pbtf)", tmp.path(),
                 before);

  // A good import, then table and import onto the .pbtf they read.
  const auto ok = pt::run_pelt("btf import -q " + q(tmp / "set") + " -o " + q(tmp / "b.pbtf"));
  ASSERT_EQ(ok.status, 0) << ok.err;
  before = listing(tmp.path());
  // A .pbtf under an image's name, read and then named as the table's output.
  fs::rename(tmp / "b.pbtf", tmp / "b.png");
  before = listing(tmp.path());
  expect_refused(
      "btf table " + q(tmp / "b.png") + " -o " + q(tmp / "b.png"), tmp / "b.png",
      "pelt: error: " + (tmp / "b.png").string() + ": refusing to write an output over an input file",
      tmp.path(), before);
}

TEST(Outputs, FailedBtfImportLeavesNoPartialFile) {
  pt::TempDir tmp;
  fs::create_directory(tmp / "set");
  fs::copy_file(pt::data_dir() / "units/fur/view00_t160.png", tmp / "set/tl000 pl000 tv000 pv000.png");
  pt::write_text(tmp / "set/tl045 pl000 tv000 pv000.png", "\x89PNG\r\n\x1a\n cut short");
  const std::string before = listing(tmp.path());
  expect_refused("btf import -q " + q(tmp / "set") + " -o " + q(tmp / "out.pbtf"),
                 tmp / "set/tl000 pl000 tv000 pv000.png",
                 "tl045 pl000 tv000 pv000.png: not a readable PNG/JPEG image", tmp.path(), before);
}

TEST(Outputs, OutputIntoAMissingFolderOrOntoAFolder) {
  pt::TempDir tmp;
  copy_unit(tmp / "fur");
  const std::string before = listing(tmp.path());
  expect_refused("unit sheet " + q(tmp / "fur") + " -o " + q(tmp / "no/such/dir/s.png"),
                 tmp / "fur/unit.json", "s.png: its folder does not exist", tmp.path(), before);
  fs::create_directory(tmp / "dir.png");
  expect_refused("unit sheet " + q(tmp / "fur") + " -o " + q(tmp / "dir.png"), tmp / "fur/unit.json",
                 "dir.png: is a folder, expected a file to write", tmp.path(), listing(tmp.path()));
}

namespace {
// A small scene in `dir`: the sphere with a copy of the fur unit, 64 x 64 pixels.
fs::path small_scene(const fs::path& dir) {
  copy_unit(dir / "fur");
  const fs::path scene = dir / "scene.json";
  pt::write_text(scene, "{\"mesh\": \"" + (pt::data_dir() / "meshes/sphere.obj").string() +
                            "\", \"unit\": {\"path\": \"fur\"}, \"sampling\": {\"count\": 200}, "
                            "\"image\": {\"width\": 64, \"height\": 64}}");
  return scene;
}
}  // namespace

TEST(Outputs, RenderRefusesToOverwriteAnInputBeforeRendering) {
  pt::TempDir tmp;
  const fs::path scene = small_scene(tmp.path());
  const std::string before = listing(tmp.path());
  const fs::path img = tmp / "fur/view01_t130.png";
  expect_refused("render -q " + q(scene) + " -o " + q(img), img,
                 "pelt: error: " + img.string() + ": refusing to write an output over an input file",
                 tmp.path(), before);
}

TEST(Outputs, RenderWithABadLayersFolderWritesNothing) {
  pt::TempDir tmp;
  const fs::path scene = small_scene(tmp.path());
  fs::create_directories(tmp / "layers/btf.png");  // a folder where a layer goes
  const std::string before = listing(tmp.path());
  expect_refused("render -q " + q(scene) + " -o " + q(tmp / "out.png") + " --layers " + q(tmp / "layers"),
                 scene, (tmp / "layers/btf.png").string() + ": is a folder, expected a file to write",
                 tmp.path(), before);
  // The same folder without the obstacle: the image and all three layers.
  fs::remove(tmp / "layers/btf.png");
  const auto r =
      pt::run_pelt("render -q " + q(scene) + " -o " + q(tmp / "out.png") + " --layers " + q(tmp / "layers"));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f :
       {"out.png", "layers/pattern.png", "layers/pattern.exr", "layers/btf.png", "layers/final.png"})
    EXPECT_TRUE(fs::is_regular_file(tmp / f)) << f;
}
