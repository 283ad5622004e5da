// Every input a fuzzer found a bug with, kept in tests/bad_inputs/fuzz/<target>/, run through the
// same in-memory parser as the fuzz target (fuzz/fuzz_<target>.cpp): it may be refused as bad
// input, but nothing else (under the sanitizer build, no memory error or undefined behaviour).

#include <pelt/btf/import.h>
#include <pelt/btf/pbtf.h>
#include <pelt/btf/zip.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/geometry/mesh.h>
#include <pelt/io/image_io.h>
#include <pelt/scene/scene_desc.h>
#include <pelt/strands/tfx.h>
#include <pelt/material/unit_storage.h>
#include <pelt/scene/scene_desc.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <filesystem>
#include <functional>
#include <map>

namespace fs = std::filesystem;
using namespace pelt;
namespace pt = pelt::testing;

namespace {

Image stand_in(const fs::path&) {
  return Image(8, 12, 2);
}

const std::map<std::string, std::function<void(const std::string&)>>& parsers() {
  static const std::map<std::string, std::function<void(const std::string&)>> m = {
      {"obj", [](const std::string& b) { parse_obj(b, "f.obj"); }},
      {"ply", [](const std::string& b) { parse_ply(b, "f.ply"); }},
      {"off", [](const std::string& b) { parse_off(b, "f.off"); }},
      {"gltf", [](const std::string& b) { parse_gltf(b, "f.gltf", "/nonexistent/pelt-fuzz"); }},
      {"image", [](const std::string& b) { decode_image(b, "f.img"); }},
      {"scene", [](const std::string& b) { parse_scene_text(b, "f.json", "/nonexistent/pelt-fuzz"); }},
      {"unit",
       [](const std::string& b) { parse_unit(b, "f/unit.json", "/nonexistent/pelt-fuzz", stand_in); }},
      {"pbtf", [](const std::string& b) { decode_pbtf(b, "f.pbtf"); }},
      {"tfx", [](const std::string& b) { parse_tfx(b, "f.tfx"); }},
      {"zip",
       [](const std::string& b) {
         ZipReader zip(b, "f.zip");
         for (const ZipEntry& e : zip.entries()) {
           parse_btf_image_name(fs::path(e.name).stem().string());
           try {
             zip.read(e);
           } catch (const InputError&) {
           }
         }
       }},
  };
  return m;
}

}  // namespace

TEST(FuzzRegressions, FoundInputsAreRefusedCleanly) {
  const fs::path root = fs::path(PELT_SOURCE_DIR) / "tests/bad_inputs/fuzz";
  const size_t saved = memory_ceiling();
  set_memory_ceiling(size_t(64) << 20);
  size_t n = 0;
  for (const auto& dir : fs::directory_iterator(root)) {
    const std::string target = dir.path().filename().string();
    ASSERT_TRUE(parsers().count(target)) << "no parser for tests/bad_inputs/fuzz/" << target;
    for (const auto& f : fs::directory_iterator(dir.path())) {
      SCOPED_TRACE(f.path().string());
      try {
        parsers().at(target)(pt::read_text(f.path()));
      } catch (const InputError&) {
      } catch (const MemoryLimitError&) {
      }
      ++n;
    }
  }
  set_memory_ceiling(saved);
  EXPECT_GT(n, 0u);
}
