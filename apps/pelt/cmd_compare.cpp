// pelt compare A B [--body BODY] [--twin B2] [--json] [--diff OUT]: fidelity metrics of a render (A) against
// a reference (B); docs/fidelity.md says what each number means.
#include <pelt/io/image_io.h>
#include <pelt/metrics/compare.h>

#include "commands.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

namespace pelt::cli {
namespace {

struct CompareCliOptions {
  std::string a, b, body, twin, twin_a, diff, key = "auto";
  bool json = false;
  float diff_gain = 4.0f;
  int coarse = 0;  // 0: 4 x the fur scale
  metrics::CompareOptions m;
};

// "n/a" for an undefined value.
std::string num(double v, const char* fmt = "%.4f") {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

nlohmann::ordered_json image_json(const metrics::ImageStats& s) {
  nlohmann::ordered_json q = nlohmann::ordered_json::object();
  for (size_t k = 0; k < metrics::kQuantileLevels.size(); ++k)
    q["p" + std::to_string(int(std::lround(metrics::kQuantileLevels[k] * 100)))] = s.quantiles[k];
  return {{"key", s.key},
          {"covered_px", s.covered_px},
          {"mean_luminance", s.mean_luminance},
          {"strand_contrast", s.strand_contrast},
          {"strand_contrast_raw", s.strand_contrast_raw},
          {"noise_fraction", std::isfinite(s.noise_fraction) ? nlohmann::ordered_json(s.noise_fraction)
                                                             : nlohmann::ordered_json(nullptr)},
          {"coherence", s.gradients.coherence},
          {"local_coherence", s.gradients.local_coherence},
          {"orientation_deg", s.gradients.orientation_deg},
          {"quantiles", q},
          {"black_px", s.black_px},
          {"black_fraction", s.black_fraction}};
}

void print_json(const CompareCliOptions& o, const metrics::CompareResult& r) {
  nlohmann::ordered_json j;
  j["a"] = o.a;
  j["b"] = o.b;
  j["body"] = o.body.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.body);
  j["twin"] = o.twin.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.twin);
  j["twin_a"] = o.twin_a.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(o.twin_a);
  j["width"] = r.width;
  j["height"] = r.height;
  j["settings"] = {{"scale_px", o.m.scale_px},
                   {"coarse_px", o.m.coarse_px},
                   {"band_px", o.m.band_px},
                   {"covered_threshold", o.m.covered_threshold},
                   {"black_threshold", o.m.black_threshold},
                   {"dark_radius_px", o.m.dark_radius_px},
                   {"key", o.key}};
  j["coverage_iou"] = r.coverage_iou;
  j["band_iou"] = r.band_iou;
  j["band_source"] = r.band_from_body ? "body" : "reference";
  j["band_pixels"] = r.band_px;
  if (r.band_from_body) {
    j["body_key"] = r.body_key;
    j["beyond_body_a"] = r.beyond_body_a;
    j["beyond_body_b"] = r.beyond_body_b;
  }
  j["ssim"] = r.ssim;
  j["ssim_lowpass"] = r.ssim_lowpass;
  j["ssim_coarse"] = r.ssim_coarse;
  j["mean_luminance_ratio"] = r.mean_luminance_ratio;
  j["strand_contrast_ratio"] = r.strand_contrast_ratio;
  j["coherence_diff"] = r.coherence_diff;
  j["local_coherence_diff"] = r.local_coherence_diff;
  j["orientation_diff_deg"] = r.orientation_diff_deg;
  j["luminance_w1"] = r.luminance_w1;
  j["dark_threshold"] = r.dark_threshold;
  j["dark_outliers_px"] = r.dark_outliers_px;
  j["dark_outliers_fraction"] = r.dark_outliers_fraction;
  j["image_a"] = image_json(r.a);
  j["image_b"] = image_json(r.b);
  if (!o.diff.empty()) j["diff"] = o.diff;
  std::printf("%s\n", j.dump(2).c_str());
}

void print_text(const CompareCliOptions& o, const metrics::CompareResult& r) {
  const auto& a = r.a;
  const auto& b = r.b;
  std::printf("pelt compare: %s (A, coverage: %s) against %s (B, coverage: %s), %d x %d\n", o.a.c_str(),
              a.key.c_str(), o.b.c_str(), b.key.c_str(), r.width, r.height);
  std::printf("  %-26s %s\n", "coverage IoU", num(r.coverage_iou).c_str());
  std::printf("  %-26s %s   (%zu px within %d px of the %s's outline)\n", "band IoU", num(r.band_iou).c_str(),
              r.band_px, o.m.band_px, r.band_from_body ? "body" : "reference");
  if (r.band_from_body)
    std::printf("  %-26s %s / %s px\n", "coverage beyond the body", num(r.beyond_body_a, "%.0f").c_str(),
                num(r.beyond_body_b, "%.0f").c_str());
  std::printf("  %-26s %s\n", "SSIM", num(r.ssim).c_str());
  std::printf("  %-26s %s   (%d px blocks)\n", "SSIM low-pass", num(r.ssim_lowpass).c_str(), o.m.scale_px);
  std::printf("  %-26s %s   (%d px blocks)\n", "SSIM coarse", num(r.ssim_coarse).c_str(), o.m.coarse_px);
  std::printf("  %-26s %s   (A %s, B %s)\n", "mean luminance ratio", num(r.mean_luminance_ratio).c_str(),
              num(a.mean_luminance).c_str(), num(b.mean_luminance).c_str());
  std::printf("  %-26s %s   (A %s, B %s)\n", "strand contrast ratio", num(r.strand_contrast_ratio).c_str(),
              num(a.strand_contrast).c_str(), num(b.strand_contrast).c_str());
  if (!o.twin.empty())
    std::printf("  %-26s B %s with its noise, %s of its high-pass energy (from the twin %s)\n",
                "reference noise", num(b.strand_contrast_raw).c_str(), num(b.noise_fraction, "%.3f").c_str(),
                o.twin.c_str());
  if (!o.twin_a.empty())
    std::printf("  %-26s A %s with its noise, %s of its high-pass energy (from the twin %s)\n",
                "render noise", num(a.strand_contrast_raw).c_str(), num(a.noise_fraction, "%.3f").c_str(),
                o.twin_a.c_str());
  std::printf("  %-26s A %s, B %s   (local: A %s, B %s)\n", "gradient coherence",
              num(a.gradients.coherence).c_str(), num(b.gradients.coherence).c_str(),
              num(a.gradients.local_coherence).c_str(), num(b.gradients.local_coherence).c_str());
  std::printf("  %-26s A %s, B %s deg   (apart %s deg)\n", "streak orientation",
              num(a.gradients.orientation_deg, "%.1f").c_str(),
              num(b.gradients.orientation_deg, "%.1f").c_str(), num(r.orientation_diff_deg, "%.1f").c_str());
  std::printf("  %-26s A %s / %s / %s, B %s / %s / %s   (W1 / mean %s)\n", "luminance p1 / p50 / p99",
              num(a.quantiles[0]).c_str(), num(a.quantiles[3]).c_str(), num(a.quantiles[6]).c_str(),
              num(b.quantiles[0]).c_str(), num(b.quantiles[3]).c_str(), num(b.quantiles[6]).c_str(),
              num(r.luminance_w1).c_str());
  std::printf("  %-26s A %zu (%s), B %zu (%s)   (covered, luminance < %g)\n", "black pixels", a.black_px,
              num(a.black_fraction).c_str(), b.black_px, num(b.black_fraction).c_str(), o.m.black_threshold);
  std::printf("  %-26s %zu (%s of A's covered)   (below B's 1 %% quantile %s, B not dark within %d px)\n",
              "dark outliers", r.dark_outliers_px, num(r.dark_outliers_fraction).c_str(),
              num(r.dark_threshold, "%.5f").c_str(), o.m.dark_radius_px);
  std::printf("  %-26s A %zu, B %zu px\n", "covered", a.covered_px, b.covered_px);
  if (!o.diff.empty()) std::printf("wrote %s (difference of the display luminance)\n", o.diff.c_str());
}

void run(CompareCliOptions& o) {
  apply_common_options();
  o.m.key = metrics::parse_coverage_key(o.key);
  o.m.coarse_px = o.coarse > 0 ? o.coarse : 4 * o.m.scale_px;
  const metrics::NamedImage a{read_image(o.a), o.a}, b{read_image(o.b), o.b};
  std::optional<metrics::NamedImage> body;
  if (!o.body.empty()) body = metrics::NamedImage{read_image(o.body), o.body};
  std::optional<metrics::NamedImage> twin, twin_a;
  if (!o.twin.empty()) twin = metrics::NamedImage{read_image(o.twin), o.twin};
  if (!o.twin_a.empty()) twin_a = metrics::NamedImage{read_image(o.twin_a), o.twin_a};
  const metrics::CompareResult r = metrics::compare_images(
      a, b, body ? &*body : nullptr, o.m, twin ? &*twin : nullptr, twin_a ? &*twin_a : nullptr);
  if (!o.diff.empty()) write_image(o.diff, metrics::difference_image(a, b, o.m, o.diff_gain));
  if (o.json)
    print_json(o, r);
  else
    print_text(o, r);
}

void register_compare(CLI::App& app) {
  static CompareCliOptions o;
  auto* sub = app.add_subcommand(
      "compare",
      "Fidelity metrics of a render (A) against a reference (B): coverage, SSIM, shading, structure");
  sub->add_option("A", o.a, "The render (PNG 8/16-bit or EXR; gray, RGB or RGBA)")->required();
  sub->add_option("B", o.b, "The reference, the same size")->required();
  sub->add_option("--body", o.body,
                  "The bare body rendered with the same camera: its outline gives the band");
  sub->add_option("--twin", o.twin,
                  "B rendered again with another sampling (noise) seed, nothing else changed: B's "
                  "strand contrast and gradient statistics are then those of B without its noise");
  sub->add_option("--twin-a", o.twin_a, "The same for A, when A is path-traced too");
  sub->add_flag("--json", o.json, "Print one JSON object");
  sub->add_option("--diff", o.diff, "Write the difference image (.png or .exr)");
  sub->add_option("--diff-gain", o.diff_gain, "Scale of the difference image")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--scale", o.m.scale_px, "The fur's scale in pixels: low-pass block and high-pass window")
      ->capture_default_str()
      ->check(CLI::Range(2, 4096));
  sub->add_option("--coarse", o.coarse, "Block of the coarse SSIM in pixels (default: 4 x --scale)")
      ->check(CLI::Range(1, 65536));
  sub->add_option("--band", o.m.band_px, "Half-width of the band around the outline, pixels")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--key", o.key, "Coverage: auto, alpha, none or #rrggbb (a backdrop colour)")
      ->capture_default_str();
  sub->add_option("--covered", o.m.covered_threshold, "Coverage at which a pixel counts as covered")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  sub->add_option("--black", o.m.black_threshold, "Linear luminance below which a covered pixel is black")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--dark-radius", o.m.dark_radius_px,
                  "Dark outliers: the reference counts as dark within this many pixels")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(75, register_compare);

}  // namespace
}  // namespace pelt::cli
