// pelt btf import|synth|info|eval|table|disc|compare: low-pass-filtered BTFs (§3, §4.5).
#include <pelt/btf/btf.h>
#include <pelt/btf/compare.h>
#include <pelt/btf/import.h>
#include <pelt/btf/pbtf.h>
#include <pelt/btf/synth.h>
#include <pelt/btf/table.h>
#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/text.h>
#include <pelt/io/image_io.h>

#include "commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

namespace pelt::cli {

namespace {

// "30,60" -> (30, 60): an angle pair in degrees.
Vec2 parse_pair(const std::string& text, const char* option, float lo0, float hi0, float lo1, float hi1) {
  const size_t comma = text.find(',');
  size_t used0 = 0, used1 = 0;
  float a = 0, b = 0;
  bool ok = comma != std::string::npos;
  try {
    if (ok) {
      const std::string s0 = text.substr(0, comma), s1 = text.substr(comma + 1);
      a = std::stof(s0, &used0);
      b = std::stof(s1, &used1);
      ok = used0 == s0.size() && used1 == s1.size() && std::isfinite(a) && std::isfinite(b);
    }
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok) throw UsageError(std::string(option) + ": expected two numbers 'A,B', got " + quote_bytes(text));
  if (a < lo0 || a > hi0 || b < lo1 || b > hi1) {
    throw UsageError(std::string(option) + ": " + compact_number(a) + "," + compact_number(b) +
                     " is out of range (" + compact_number(lo0) + ".." + compact_number(hi0) + ", " +
                     compact_number(lo1) + ".." + compact_number(hi1) + ")");
  }
  return Vec2(a, b);
}

// --precision half|float, for the commands that write a .pbtf.
void add_precision_option(CLI::App& sub, std::string& precision) {
  sub.add_option("--precision", precision, "Stored values: half (float16) or float (float32)")
      ->check(CLI::IsMember({"half", "float"}));
}

PbtfPrecision parse_precision(const std::string& p) {
  return p == "float" ? PbtfPrecision::Float : PbtfPrecision::Half;
}

// 1234567 -> "1,234,567". Built front to back by appending (inserting into the string made GCC 12
// report a -Wrestrict false positive).
std::string with_commas(uint64_t v) {
  const std::string digits = std::to_string(v);
  std::string s;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) s += ',';
    s += digits[i];
  }
  return s;
}

std::string bytes_text(uint64_t v) {
  return with_commas(v) + " bytes (" + format_bytes(v) + ")";
}

// "0 (1), 15 (6), 30 (12)": elevations with their azimuth counts.
std::string rings(const std::vector<HemiDirection>& d) {
  std::map<float, int> count;
  for (const HemiDirection& x : d) ++count[x.theta_deg];
  std::string s;
  char buf[64];
  for (const auto& [t, n] : count) {
    std::snprintf(buf, sizeof buf, "%s%g (%d)", s.empty() ? "" : ", ", double(t), n);
    s += buf;
  }
  return s;
}

void print_sizes(const LowPassBtf& btf, PbtfPrecision precision, uint64_t before, const char* before_what) {
  const uint64_t after = uint64_t(btf.data().size()) * (precision == PbtfPrecision::Half ? 2 : 4);
  std::printf("before:   %s %s\n", bytes_text(before).c_str(), before_what);
  std::printf("after:    %s as %s at K = %d (%d x %d texels) -> %.0f times smaller\n",
              bytes_text(after).c_str(), precision == PbtfPrecision::Half ? "float16" : "float32", btf.k(),
              btf.k(), btf.k(), double(before) / double(after));
}

// The sizes of a BTF just written to `out` (from `raw_bytes` of 8-bit RGB images) and the file.
void report_written(const LowPassBtf& b, const std::string& precision, uint64_t raw_bytes,
                    const std::string& out) {
  print_sizes(b, parse_precision(precision), raw_bytes, "as 8-bit RGB");
  std::printf("wrote:    %s (%s)\n", out.c_str(), bytes_text(std::filesystem::file_size(out)).c_str());
}

// ---- btf import

struct BtfImportCliOptions {
  std::string source, out, precision = "half";
  int k = 1;
};

void run(const BtfImportCliOptions& o) {
  note_inputs({o.source});
  check_output_file(o.out, {".pbtf"}, Replace::WithForce);
  BtfImportReport r;
  const LowPassBtf b = import_btf(o.source, BtfImportOptions{o.k}, &r);
  write_pbtf(o.out, b, parse_precision(o.precision));
  std::printf("imported: %s (%s, %s layout): %zu images, %d views x %d lights, %d x %d texels each\n",
              o.source.c_str(), r.container.c_str(), r.layout.c_str(), r.images, r.views, r.lights, r.width,
              r.height);
  if (r.ignored_files) std::printf("ignored:  %zu files that are not images\n", r.ignored_files);
  std::printf("stored:   %s in the image files as given\n", bytes_text(r.stored_bytes).c_str());
  report_written(b, o.precision, r.raw_bytes, o.out);
}

void register_btf_import(CLI::App& btf) {
  static BtfImportCliOptions o;
  auto* sub = btf.add_subcommand(
      "import", "Import a measured BTF set (UBO2003/ATRIUM or UTIA; folder or zip) into a .pbtf");
  sub->add_option("SOURCE", o.source,
                  "Folder or .zip of images named 'tl015 pl000 tv030 pv060.jpg' (or UTIA per-view folders)")
      ->required();
  sub->add_option("-o,--output", o.out, "Output .pbtf file (an existing one is replaced only with --force)")
      ->required();
  sub->add_option("--lowpass", o.k,
                  "Texels a side after the low-pass filter (K; 1 = one colour per direction pair)")
      ->check(CLI::Range(1, 4096));
  add_precision_option(*sub, o.precision);
  add_common_options(*sub);
  add_force_option(*sub);
  sub->callback([] { run(o); });
}

// ---- btf synth

struct BtfSynthCliOptions {
  std::string preset = "fur", out, precision = "half",
              fibre = "chiang";  // closest to a Cycles acquisition (docs/btf.md)
  int k = 1, size = 64;
  uint64_t seed = 1;
};

void run(const BtfSynthCliOptions& o) {
  if (o.k > o.size)
    throw UsageError("--lowpass: " + std::to_string(o.k) + " exceeds --size " + std::to_string(o.size));
  check_output_file(o.out, {".pbtf"}, Replace::WithForce);
  BtfSynthOptions opt;
  opt.preset = o.preset;
  opt.k = o.k;
  opt.size = o.size;
  opt.seed = o.seed;
  opt.fibre = parse_fibre_model(o.fibre);
  BtfSynthReport r;
  const LowPassBtf b = synthesize_btf(opt, &r);
  write_pbtf(o.out, b, parse_precision(o.precision));
  std::printf("rendered: %s patch, %d views x %d lights = %zu images of %d x %d pixels\n", o.preset.c_str(),
              b.view_count(), b.light_count(), r.images, o.size, o.size);
  report_written(b, o.precision, r.raw_bytes, o.out);
}

void register_btf_synth(CLI::App& btf) {
  static BtfSynthCliOptions o;
  auto* sub = btf.add_subcommand(
      "synth", "Synthesise a BTF by rendering a procedural strand patch under the UBO2003 sampling");
  add_preset_option(*sub, o.preset);
  sub->add_option("-o,--output", o.out, "Output .pbtf file (an existing one is replaced only with --force)")
      ->required();
  sub->add_option("--lowpass", o.k, "Texels a side after the low-pass filter (K)")->check(CLI::Range(1, 256));
  sub->add_option("--size", o.size, "Pixels a side of each rendered (view, light) image before filtering")
      ->check(CLI::Range(8, 1024));
  sub->add_option("--seed", o.seed, "Seed of the procedural patch");
  sub->add_option(
      "--fibre", o.fibre,
      "Fibre model: chiang (default: Chiang et al. 2016's hair fibre, Cycles' Principled Hair, with "
      "forward and multiple scattering; the closest to a Cycles acquisition), kajiya-kay or lambert "
      "(an energy-conserving cylinder)");
  add_precision_option(*sub, o.precision);
  add_common_options(*sub);
  add_force_option(*sub);
  sub->callback([] { run(o); });
}

// ---- btf info

struct BtfInfoOptions {
  std::string file;
  bool list = false;  // --directions
};

// Every view and light direction, one a line (btf info --directions).
void print_directions(const LowPassBtf& b) {
  for (int pass = 0; pass < 2; ++pass) {
    const auto& d = pass == 0 ? b.views() : b.lights();
    for (size_t i = 0; i < d.size(); ++i) {
      std::printf("%s %3zu: theta %g, phi %g\n", pass == 0 ? "view " : "light", i, double(d[i].theta_deg),
                  double(d[i].phi_deg));
    }
  }
}

void run(const BtfInfoOptions& o) {
  PbtfInfo info;
  const LowPassBtf b = read_pbtf(o.file, &info);
  float lo = INFINITY, hi = -INFINITY;
  double sum = 0;
  for (float v : b.data()) lo = std::min(lo, v), hi = std::max(hi, v), sum += v;
  std::printf("file:        %s\n", o.file.c_str());
  std::printf("format:      .pbtf version %u, %s values\n", info.version,
              info.precision == PbtfPrecision::Half ? "float16" : "float32");
  std::printf("size:        %s in the file, %s of values\n", bytes_text(info.file_bytes).c_str(),
              bytes_text(info.data_bytes).c_str());
  std::printf("views:       %d directions; theta (azimuths): %s\n", b.view_count(), rings(b.views()).c_str());
  std::printf("lights:      %d directions; theta (azimuths): %s\n", b.light_count(),
              rings(b.lights()).c_str());
  std::printf("texels:      %d x %d (K = %d)\n", b.k(), b.k(), b.k());
  std::printf("table:       %d views x %d lights x %d texels x RGB = %zu values (%s as float in memory)\n",
              b.view_count(), b.light_count(), b.k() * b.k(), b.data().size(),
              format_bytes(b.data().size() * 4).c_str());
  std::printf("values:      min %.6g, mean %.6g, max %.6g (linear RGB)\n", double(lo),
              sum / double(b.data().size()), double(hi));
  std::printf("description: %s\n", b.description.empty() ? "(none)" : printable(b.description).c_str());
  if (o.list) print_directions(b);
}

void register_btf_info(CLI::App& btf) {
  static BtfInfoOptions o;
  auto* sub = btf.add_subcommand("info", "Print a .pbtf file's sampling, texel grid and size");
  sub->add_option("FILE", o.file, ".pbtf file")->required();
  sub->add_flag("--directions", o.list, "List every view and light direction");
  sub->callback([] { run(o); });
}

// ---- btf eval

struct BtfEvalOptions {
  std::string file, view, light, uv = "0.5,0.5";
};

void run(const BtfEvalOptions& o) {
  const Vec2 v = parse_pair(o.view, "--view", 0, 180, -360, 360);
  const Vec2 l = parse_pair(o.light, "--light", 0, 180, -360, 360);
  const Vec2 t = parse_pair(o.uv, "--uv", -1e6f, 1e6f, -1e6f, 1e6f);
  const LowPassBtf b = read_pbtf(o.file);
  const Vec3 rgb = b.eval(t, direction_from_angles(v.x, v.y), direction_from_angles(l.x, l.y));
  std::printf("%.6f %.6f %.6f\n", double(rgb.x), double(rgb.y), double(rgb.z));
}

void register_btf_eval(CLI::App& btf) {
  static BtfEvalOptions o;
  auto* sub = btf.add_subcommand(
      "eval", "Print the interpolated linear RGB for a view and a light direction (degrees)");
  sub->add_option("FILE", o.file, ".pbtf file")->required();
  sub->add_option("--view", o.view,
                  "View direction THETA,PHI in degrees (theta > 90: below the horizon, clamped)")
      ->required();
  sub->add_option("--light", o.light,
                  "Light direction THETA,PHI in degrees (past the BTF's horizon fade: no light)")
      ->required();
  sub->add_option("--uv", o.uv, "Texture coordinates U,V (wrap)");
  sub->callback([] { run(o); });
}

// ---- btf table

struct BtfTableOptions {
  std::string file, out;
  int cell = 6;
  float exposure = 0;
};

void run(const BtfTableOptions& o) {
  note_inputs({o.file});
  check_output_file(o.out, {".png", ".exr"}, Replace::Yes);
  const LowPassBtf b = read_pbtf(o.file);
  const Image img = btf_table_image(b, o.cell, o.exposure);
  write_image(o.out, img);
  std::printf("wrote: %s (%d x %d pixels: %d views down, %d lights across, K x K texels per cell)\n",
              o.out.c_str(), img.width(), img.height(), b.view_count(), b.light_count());
}

void register_btf_table(CLI::App& btf) {
  static BtfTableOptions o;
  auto* sub = btf.add_subcommand("table", "Render a .pbtf as a picture: one cell per (view, light) pair");
  sub->add_option("FILE", o.file, ".pbtf file")->required();
  sub->add_option("-o,--output", o.out, "Output PNG or EXR")->required();
  sub->add_option("--cell", o.cell, "Pixels a side of each (view, light) cell")->check(CLI::Range(1, 64));
  sub->add_option("--exposure", o.exposure, "Scale applied before writing (0 = map the 99th percentile to 1)")
      ->check(CLI::NonNegativeNumber);
  sub->callback([] { run(o); });
}

// ---- btf disc

struct BtfDiscOptions {
  std::string file, out, view = "45,0", uv = "0.5,0.5";
  int size = 256;
  float exposure = 0;
  bool marks = false;
};

void run(const BtfDiscOptions& o) {
  const Vec2 v = parse_pair(o.view, "--view", 0, 180, -360, 360);
  const Vec2 t = parse_pair(o.uv, "--uv", -1e6f, 1e6f, -1e6f, 1e6f);
  note_inputs({o.file});
  check_output_file(o.out, {".png", ".exr"}, Replace::Yes);
  const LowPassBtf b = read_pbtf(o.file);
  write_image(o.out,
              btf_light_disc_image(b, direction_from_angles(v.x, v.y), t, o.size, o.exposure, o.marks));
  std::printf("wrote: %s (%d x %d pixels: light hemisphere, centre = normal, rim = horizon, +x = tilt)\n",
              o.out.c_str(), o.size, o.size);
}

void register_btf_disc(CLI::App& btf) {
  static BtfDiscOptions o;
  auto* sub =
      btf.add_subcommand("disc", "Render the interpolated BTF over the light hemisphere for one view");
  sub->add_option("FILE", o.file, ".pbtf file")->required();
  sub->add_option("-o,--output", o.out, "Output PNG or EXR")->required();
  sub->add_option("--view", o.view, "View direction THETA,PHI in degrees");
  sub->add_option("--uv", o.uv, "Texture coordinates U,V");
  sub->add_option("--size", o.size, "Pixels a side")->check(CLI::Range(8, 4096));
  sub->add_option("--exposure", o.exposure,
                  "Scale applied before writing (0 = the brightest value maps to 1)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--marks", o.marks, "Dot the sampled light directions");
  sub->callback([] { run(o); });
}

// ---- btf compare

struct BtfCompareCliOptions {
  std::string a, b;
  float floor = 1e-3f;
};

void print_bins(const char* heading, const std::vector<BtfCompareBin>& bins) {
  std::printf("\n%-14s %6s %8s %10s %9s %9s\n", heading, "pairs", "A/B", "mean|log|", "mean A", "mean B");
  for (const BtfCompareBin& x : bins) {
    if (!x.pairs) continue;
    std::printf("%-14s %6zu %8.3f %10.3f %9.4f %9.4f\n", x.label.c_str(), x.pairs, x.ratio(),
                x.mean_abs_log(), x.mean_a(), x.mean_b());
  }
}

void run(const BtfCompareCliOptions& o) {
  const LowPassBtf a = read_pbtf(o.a), b = read_pbtf(o.b);
  const BtfComparison c = compare_btfs(a, b, o.floor);
  if (c.overall.pairs == 0) {
    throw InputError(o.b, c.common_views && c.common_lights
                              ? "every (view, light) pair it shares with " + o.a + " is below the floor " +
                                    compact_number(o.floor)
                              : "shares no (view, light) direction pair with " + o.a);
  }
  std::printf("A:      %s (%d views x %d lights, K = %d)\n", o.a.c_str(), a.view_count(), a.light_count(),
              a.k());
  std::printf("B:      %s (%d views x %d lights, K = %d)\n", o.b.c_str(), b.view_count(), b.light_count(),
              b.k());
  std::printf(
      "pairs:  %zu compared (%zu views x %zu lights in both); %zu skipped (both below %g), %zu raised to "
      "it\n",
      c.overall.pairs, c.common_views, c.common_lights, c.skipped, double(c.floor), c.clamped);
  std::printf("luminance A/B: %.3f (geometric mean), mean |log ratio| %.3f; mean A %.4f, mean B %.4f\n",
              c.overall.ratio(), c.overall.mean_abs_log(), c.overall.mean_a(), c.overall.mean_b());
  print_bins("light theta", c.by_light_theta);
  print_bins("view theta", c.by_view_theta);
  print_bins("|phi_l-phi_v|", c.by_azimuth);
}

void register_btf_compare(CLI::App& btf) {
  static BtfCompareCliOptions o;
  auto* sub = btf.add_subcommand(
      "compare", "How close BTF A is to BTF B: luminance ratios over the direction pairs both sample");
  sub->add_option("A", o.a, ".pbtf file (e.g. a synthetic BTF)")->required();
  sub->add_option("B", o.b, ".pbtf file to hold it against (e.g. an acquired BTF)")->required();
  sub->add_option("--floor", o.floor,
                  "Luminance below which a value counts as dark (both dark: skipped; one: raised to it)")
      ->check(CLI::PositiveNumber);
  sub->callback([] { run(o); });
}

// ---- btf: the parent command, which only holds its sub-subcommands

void register_btf(CLI::App& app) {
  auto* btf = app.add_subcommand(
      "btf", "Low-pass-filtered BTFs: import measured sets, synthesise, inspect, evaluate");
  btf->require_subcommand(1);
  register_btf_import(*btf);
  register_btf_synth(*btf);
  register_btf_info(*btf);
  register_btf_eval(*btf);
  register_btf_table(*btf);
  register_btf_disc(*btf);
  register_btf_compare(*btf);
}
Registration reg(40, register_btf);

}  // namespace

}  // namespace pelt::cli
