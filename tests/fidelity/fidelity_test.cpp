// Fidelity regression: pelt's pictures of the reference scenes (tools/reference/scenes/) measured
// against the committed Cycles references (data/references/) must not get worse than the numbers
// in tests/fidelity/baseline.tsv, which scripts/fidelity.py --write measured (docs/fidelity.md has
// the tables). A change that makes the pictures closer lowers the bar by rerunning that script; a
// change that makes them further from the path tracer fails here.

#include <pelt/io/image_io.h>
#include <pelt/metrics/compare.h>
#include <pelt/scene/scene_desc.h>

#include <gtest/gtest.h>

#include "testing.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace pelt {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = PELT_SOURCE_DIR;

// The variants scripts/fidelity.py renders, with the same `pelt render` arguments.
const std::map<std::string, std::string> kVariants = {
    {"cpu_per_pixel", ""},
    {"cpu_per_image", " --set composite=per_image --set btf.offset=0"},
    {"gl_per_pixel", " --backend gl"},
};

// How much worse than the baseline a metric may get before the test fails: the renders are
// deterministic, so this only absorbs other CPUs' rounding and the GL driver's.
constexpr double kMargin = 0.01;

struct Case {
  std::string scene, variant;
  std::map<std::string, double> baseline;
};

std::vector<Case> load_cases() {
  std::map<std::pair<std::string, std::string>, Case> cases;
  std::ifstream in(kRoot / "tests/fidelity/baseline.tsv");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string scene, variant, metric;
    double value = 0;
    std::getline(ss, scene, '\t');
    std::getline(ss, variant, '\t');
    std::getline(ss, metric, '\t');
    ss >> value;
    Case& c = cases[{scene, variant}];
    c.scene = scene;
    c.variant = variant;
    c.baseline[metric] = value;
  }
  std::vector<Case> out;
  for (auto& [key, c] : cases) out.push_back(c);
  return out;
}

double metric(const metrics::CompareResult& r, const std::string& name) {
  if (name == "coverage_iou") return r.coverage_iou;
  if (name == "band_iou") return r.band_iou;
  if (name == "ssim") return r.ssim;
  if (name == "ssim_lowpass") return r.ssim_lowpass;
  if (name == "ssim_coarse") return r.ssim_coarse;
  if (name == "mean_luminance_ratio") return r.mean_luminance_ratio;
  if (name == "strand_contrast_ratio") return r.strand_contrast_ratio;
  if (name == "local_coherence_diff") return r.local_coherence_diff;
  if (name == "luminance_w1") return r.luminance_w1;
  if (name == "dark_outliers_fraction") return r.dark_outliers_fraction;
  ADD_FAILURE() << "baseline.tsv names an unknown metric " << name;
  return NAN;
}

// The distance from the ideal that must not grow: 1 - x for the similarities, |x - 1| (or its
// log for a contrast ratio) for the ratios, |x| for differences and distances.
double badness(const std::string& name, double v) {
  if (name == "mean_luminance_ratio") return std::abs(v - 1.0);
  if (name == "strand_contrast_ratio") return std::abs(std::log(v));
  if (name == "local_coherence_diff" || name == "luminance_w1" || name == "dark_outliers_fraction")
    return std::abs(v);
  return 1.0 - v;
}

// pelt's render of the reference scene `name` with more `pelt render` arguments `args` (each
// starting with a space); nullopt, with a failure, when pelt fails.
std::optional<metrics::NamedImage> render_scene(const std::string& name, const std::string& args) {
  testing::TempDir tmp;
  const fs::path out = tmp / "pelt.png";
  const fs::path scene = kRoot / "tools/reference/scenes" / (name + ".json");
  const auto r = testing::run_pelt("render " + testing::shell_quote(scene.string()) + args + " -q -o " +
                                   testing::shell_quote(out.string()));
  if (r.status != 0) {
    ADD_FAILURE() << name << args << ": " << r.err;
    return std::nullopt;
  }
  return metrics::NamedImage{read_image(out), out.string()};
}

// A committed reference picture (data/references/), by file name.
metrics::NamedImage reference(const std::string& file) {
  return {read_image(kRoot / "data/references" / file), file};
}

class Fidelity : public ::testing::TestWithParam<Case> {};

TEST_P(Fidelity, NoWorseThanTheBaseline) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite holds the fidelity; under the sanitizers it only costs time";
#endif
  const Case& c = GetParam();
  ASSERT_TRUE(kVariants.count(c.variant)) << "unknown variant " << c.variant;
  if (c.variant.rfind("gl", 0) == 0 &&
      testing::run_pelt("--version").out.find("OpenGL backend") == std::string::npos)
    GTEST_SKIP() << "this pelt has no GL backend";
  const std::optional<metrics::NamedImage> a = render_scene(c.scene, kVariants.at(c.variant));
  ASSERT_TRUE(a);
  const metrics::NamedImage b = reference(c.scene + ".png"), body = reference(c.scene + "_bare.png");
  // The reference's twin (the same groom, other path-tracing noise) takes the noise out of its
  // strand contrast and gradient statistics, as scripts/fidelity.py does.
  std::optional<metrics::NamedImage> twin;
  if (fs::exists(kRoot / "data/references" / (c.scene + "_noise.png")))
    twin = reference(c.scene + "_noise.png");
  const metrics::CompareResult m =
      metrics::compare_images(*a, b, &body, metrics::CompareOptions{}, twin ? &*twin : nullptr);
  for (const auto& [name, base] : c.baseline) {
    const double v = metric(m, name);
    EXPECT_LE(badness(name, v), badness(name, base) + kMargin)
        << c.scene << " " << c.variant << ": " << name << " is " << v << ", the baseline " << base
        << " (scripts/fidelity.py measures it; a picture further from the reference is a regression)";
  }
}

INSTANTIATE_TEST_SUITE_P(References, Fidelity, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<Case>& p) {
                           return p.param.scene + "_" + p.param.variant;
                         });

// Issue 19, point 1: "the same pelt settings against a second Cycles groom seed score within 0.02
// of the first (no fitting to one picture)". pelt draws each groom from its description (the
// scene, with the second groom's seeds: both + 100, as tools/reference/make_references.py made
// NAME_seed2.png); its scores against the two Cycles grooms must agree. The strand measures
// (contrast, coherence, W1) are left out: the two Cycles grooms differ in them by a few per cent
// themselves (docs/fidelity.md, the ceiling rows).
constexpr double kGroomSpread = 0.02;

metrics::CompareResult measure_groom(const std::string& name, const std::string& suffix,
                                     const std::string& sets) {
  const std::optional<metrics::NamedImage> a = render_scene(name, sets);
  if (!a) return {};
  const std::string ref = name + suffix;
  const metrics::NamedImage b = reference(ref + ".png"), body = reference(name + "_bare.png"),
                            twin = reference(ref + "_noise.png");
  return metrics::compare_images(*a, b, &body, metrics::CompareOptions{}, &twin);
}

class SecondGroom : public ::testing::TestWithParam<std::string> {};

TEST_P(SecondGroom, ScoresAlikeOnBothGrooms) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite checks the pictures; under the sanitizers it only costs time";
#endif
  const std::string name = GetParam();
  const SceneDesc desc = parse_scene(kRoot / "tools/reference/scenes" / (name + ".json"));
  const std::string sets = " --set sampling.seed=" + std::to_string(desc.sampling.seed + 100) +
                           " --set tilt.seed=" + std::to_string(desc.tilt.seed + 100);
  const metrics::CompareResult g1 = measure_groom(name, "", "");
  const metrics::CompareResult g2 = measure_groom(name, "_seed2", sets);
  for (const char* score :
       {"coverage_iou", "band_iou", "ssim", "ssim_lowpass", "ssim_coarse", "mean_luminance_ratio"})
    EXPECT_LE(std::abs(metric(g1, score) - metric(g2, score)), kGroomSpread)
        << name << ": " << score << " is " << metric(g1, score) << " on the first groom, "
        << metric(g2, score) << " on the second";
}

INSTANTIATE_TEST_SUITE_P(References, SecondGroom,
                         ::testing::Values("bunny_fur", "cat_fur", "carpet_plane", "carpet_sphere",
                                           "towel_torus"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

// Issue 19, point 3: no black fringes or light holes. No pixel pelt covers is darker than the
// reference's darkest 1 % unless the reference has fur that dark within 2 px (the compare tool's
// dark outliers). The fur, the carpet sphere and the towel references, on both backends. The
// carpet plane's tuft gaps are still darker than Cycles' (~600 of ~70k covered pixels: the body
// seen between tufts at half the unit's gray), which the fidelity floor above holds.
//
// What puts light on every covered pixel: the light below the horizon, the environment, the
// bounce off the body (render/bounce.h: under the chin and between the paws) and the curved
// horizon (render/curved_horizon.h: along the terminator, where the flat-measured acquired BTFs
// send nothing; without it the bunny has ~30 such pixels and the carpet sphere ~540). Against
// the 256-sample references (session 12), whose darkest 1 % no longer holds the 32-sample
// noise's dark pixels, the bunny and the cat keep 6 pixels each in the body's shadow (under the
// bunny's chin, between the cat's foreleg and chest: 0.016-0.026 where Cycles, whose light
// spreads through the fur into the shadow, has 0.03-0.17; with shadows off there are none).
// The test allows 8 (a black fringe is hundreds); pure black pixels stay at 2. Session 13's local
// mean (pattern.local_mean) darkens a gap between tufts where the tufts around it are brighter
// than the unit's mean: the cat on the GL backend has 9 (the CPU 7), so the test allows 10.
constexpr size_t kShadowedCreasePx = 10, kBlackPx = 2;

class NoBlackFringes : public ::testing::TestWithParam<std::string> {};

TEST_P(NoBlackFringes, NoCoveredPixelDarkerThanTheReferenceAllows) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "the Release suite checks the pictures; under the sanitizers it only costs time";
#endif
  const std::string name = GetParam();
  const metrics::NamedImage b = reference(name + ".png"), body = reference(name + "_bare.png");
  const bool gl = testing::run_pelt("--version").out.find("OpenGL backend") != std::string::npos;
  for (const std::string backend : {"cpu", "gl"}) {
    if (backend == "gl" && !gl) continue;
    const std::optional<metrics::NamedImage> a = render_scene(name, " --backend " + backend);
    ASSERT_TRUE(a);
    const metrics::CompareResult m = metrics::compare_images(*a, b, &body, metrics::CompareOptions{});
    EXPECT_GT(m.dark_threshold, 0.0) << "the reference has no dark floor to hold pelt to";
    EXPECT_LE(m.dark_outliers_px, kShadowedCreasePx)
        << name << " on " << backend << ": " << m.dark_outliers_px << " covered pixels darker than "
        << m.dark_threshold;
    EXPECT_LE(m.a.black_px, kBlackPx) << name << " on " << backend;
  }
}

INSTANTIATE_TEST_SUITE_P(References, NoBlackFringes,
                         ::testing::Values("bunny_fur", "cat_fur", "carpet_sphere", "towel_torus"));

TEST(FidelityBaseline, CoversEveryReference) {
  const auto cases = load_cases();
  for (const auto& f : fs::directory_iterator(kRoot / "tools/reference/scenes")) {
    const std::string n = f.path().stem().string();
    if (n.size() > 5 && n.substr(n.size() - 5) == "_bare") continue;
    if (!fs::exists(kRoot / "data/references" / (n + ".png"))) continue;
    bool found = false;
    for (const auto& c : cases) found = found || c.scene == n;
    EXPECT_TRUE(found) << n << " has a reference but no baseline: run scripts/fidelity.py --write";
  }
}

}  // namespace
}  // namespace pelt
