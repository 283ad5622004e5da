// Issue 19, "detail that vanishes": dense, small micropolygons keep their strands.
#include <pelt/metrics/compare.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "testing.h"

namespace pelt {
namespace {

// The strand contrast (RMS of the high-passed luminance over its mean, docs/fidelity.md) of the
// furry bunny with many small micropolygons, a few pixels high, the mip level chosen by `rule`.
// The threshold jitter is held at 0: on the footprint's blurred levels it turns the soft tufts
// into per-micropolygon grain, which the contrast would count as strands.
double dense_fur_contrast(const std::string& rule, const std::string& jitter = "0",
                          const std::string& sharpen = "3") {
  // The synthetic fur (data/units/fur): its tufts are the strands these numbers were written for
  // (the acquired unit the scene uses now, lit by a white environment, has less contrast: 0.32).
  const std::filesystem::path root(PELT_SOURCE_DIR);
  const Scene scene(
      parse_scene(root / "examples/bunny_fur.json",
                  {"sampling.count=40000", "micropolygons.size=0.015", "pattern.mip_level=" + rule,
                   "pattern.mip_sharpen=" + sharpen, "pattern.threshold_jitter=" + jitter, "image.width=256",
                   "image.height=256", "unit.path=" + (root / "data/units/fur").string(),
                   "btf.path=" + (root / "data/btf/fur.pbtf").string()}));
  CpuRenderer r(scene);
  const metrics::NamedImage a{r.render(scene.camera()).final, rule};
  return metrics::compare_images(a, a, nullptr, metrics::CompareOptions{}).a.strand_contrast;
}

}  // namespace

// At the footprint's level the strands, a fraction of a pixel wide, are averaged into a smooth
// surface (contrast 0.20 when written); the strand rule keeps them (0.39).
TEST(Detail, DenseSmallMicropolygonsKeepTheirStrands) {
  const double footprint = dense_fur_contrast("footprint"), strand = dense_fur_contrast("strand");
  std::printf("strand contrast at 40k points, size 0.015, 256 px: footprint %.3f, strand %.3f\n", footprint,
              strand);
  EXPECT_GT(strand, 1.5 * footprint);
  EXPECT_GT(strand, 0.3);
  EXPECT_GT(dense_fur_contrast("strand", "0.3"), 0.3);  // and with the threshold jitter
  // pattern.mip_sharpen limits how much finer: one level keeps part of the strands' contrast, 0
  // is the footprint's level.
  const double one = dense_fur_contrast("strand", "0", "1");
  std::printf("mip_sharpen 1: %.3f\n", one);
  EXPECT_GT(one, 1.15 * footprint);
  EXPECT_LT(one, strand / 1.15);
  EXPECT_EQ(dense_fur_contrast("strand", "0", "0"), footprint);
}

}  // namespace pelt
