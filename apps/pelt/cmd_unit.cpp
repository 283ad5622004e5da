// pelt unit ...: material units (paper §4.1) — inspect, synthesise, make from photographs,
// contact sheets, compare.
#include <pelt/core/error.h>
#include <pelt/core/math.h>
#include <pelt/core/text.h>
#include <pelt/io/image_io.h>
#include <pelt/material/contact_sheet.h>
#include <pelt/material/unit_compare.h>
#include <pelt/material/unit_photos.h>
#include <pelt/material/unit_storage.h>
#include <pelt/material/unit_synth.h>

#include "commands.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>

namespace pelt::cli {

namespace {

void print_unit(const MaterialUnit& u, const std::string& dir) {
  std::printf("unit:   %s\n", dir.c_str());
  std::printf("name:   %s\n", u.name.c_str());
  if (!u.description.empty()) std::printf("about:  %s\n", u.description.c_str());
  std::printf("kind:   %s\n", unit_kind_name(u.kind));
  std::printf("views:  %zu\n", u.views.size());
  const bool aniso = u.kind == UnitKind::Anisotropic;
  std::printf("  #  theta%s  image                 size       root (u,v)    aspect  coverage  mips\n",
              aniso ? "    phi" : "");
  for (size_t i = 0; i < u.views.size(); ++i) {
    const UnitView& v = u.views[i];
    double cov = 0.0;
    for (size_t p = 0; p < v.image.pixel_count(); ++p) cov += v.image.data()[2 * p + 1];
    cov /= double(v.image.pixel_count());
    char size[32];
    std::snprintf(size, sizeof size, "%dx%d", v.image.width(), v.image.height());
    std::printf("%3zu  %5.1f", i, degrees(v.theta));
    if (aniso) std::printf("  %5.1f", degrees(v.phi));
    std::printf("  %-20s  %-9s  (%.3f,%.3f)  %6.3f  %8.3f  %4d\n", v.file.empty() ? "-" : v.file.c_str(),
                size, v.root.x, v.root.y, v.aspect, cov, u.texture.level_count(int(i)));
  }
  std::printf(
      "strand: %.2f texels wide (median run of alpha >= %.1f across the rows; pattern.mip_level strand)\n",
      u.texture.strand_width(), UnitTexture::kCoverageThreshold);
  std::printf("memory: %.1f KiB of mipmaps\n", double(u.texture.memory_bytes()) / 1024.0);
}

// ---- unit info

struct UnitInfoOptions {
  std::string dir;
};

void run(const UnitInfoOptions& o) {
  print_unit(load_unit(o.dir), o.dir);
}

void register_unit_info(CLI::App& unit) {
  static UnitInfoOptions o;
  auto* sub = unit.add_subcommand("info", "Print a material unit's views and image sizes");
  sub->add_option("DIR", o.dir, "Material unit folder (holding unit.json)")->required();
  sub->callback([] { run(o); });
}

// ---- unit synth

struct UnitSynthCliOptions {
  std::string preset = "fur", out, fibre = "chiang";  // closer to a Cycles acquisition (docs/units.md)
  UnitSynthOptions synth;  // --size, --seed, --supersampling and --name land here directly
  std::vector<float> angles{160, 130, 90, 40, 10}, phis;
};

void run(const UnitSynthCliOptions& o) {
  check_output_unit(o.out);
  UnitSynthOptions opt = o.synth;
  opt.preset = parse_strand_preset(o.preset);
  opt.thetas_deg = o.angles;
  opt.phis_deg = o.phis;
  opt.fibre = parse_fibre_model(o.fibre);
  const auto t0 = std::chrono::steady_clock::now();
  const MaterialUnit u = synth_unit(opt);
  save_unit(u, o.out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("wrote %s: %s unit %s, %zu views of %dx%d, in %.2f s\n", o.out.c_str(), unit_kind_name(u.kind),
              u.name.c_str(), u.views.size(), u.views[0].image.width(), u.views[0].image.height(), s);
}

void register_unit_synth(CLI::App& unit) {
  static UnitSynthCliOptions o;
  auto* sub = unit.add_subcommand("synth", "Render a material unit from a procedural strand model");
  add_preset_option(*sub, o.preset);
  sub->add_option("--angles", o.angles, "View angles theta in degrees (angle between tilt and view)")
      ->delimiter(',');
  sub->add_option("--phi", o.phis, "Azimuths in degrees: makes an anisotropic unit with every theta x phi")
      ->delimiter(',');
  sub->add_option("--size", o.synth.size, "Image height in pixels");
  sub->add_option("--seed", o.synth.seed, "Random seed of the strand model");
  sub->add_option("--supersampling", o.synth.supersampling, "Subpixels per pixel side");
  sub->add_option("--name", o.synth.name, "The unit's name (empty: the preset's)");
  sub->add_option("--fibre", o.fibre,
                  "Fibre model: chiang (default: Chiang et al. 2016's hair fibre, Cycles' Principled Hair, "
                  "with forward and multiple scattering), kajiya-kay (the bundled units') or lambert (an "
                  "energy-conserving cylinder)");
  sub->add_option("--fill", o.synth.fill,
                  "Light each fibre gets unshadowed, a share of each light (default: the fibre's "
                  "calibrated one, 0.03 for chiang, 0.25 otherwise)")
      ->check(CLI::Range(0.0, 1.0))
      ->default_str("the fibre's");
  sub->add_option("-o,--output", o.out, "Output unit folder (an existing unit is replaced only with --force)")
      ->required();
  add_common_options(*sub);
  add_force_option(*sub);
  sub->callback([] { run(o); });
}

// ---- unit from-photos

struct UnitFromPhotosOptions {
  std::vector<std::string> images, mattes;
  std::vector<float> angles, phis, root;
  std::string out, key = "auto", name;
  int size = 128;
};

// --angles, --phi and --matte give one value per picture (--phi and --matte may be left out).
void check_counts(const UnitFromPhotosOptions& o) {
  auto count = [&](const char* option, size_t n) {
    if (n != o.images.size())
      throw UsageError(std::string(option) + ": " + std::to_string(n) + " given for " +
                       std::to_string(o.images.size()) + " pictures (one each)");
  };
  count("--angles", o.angles.size());
  if (!o.phis.empty()) count("--phi", o.phis.size());
  if (!o.mattes.empty()) count("--matte", o.mattes.size());
}

// The photographs with their mattes and angles, each angle checked.
std::vector<PhotoView> photo_views(const UnitFromPhotosOptions& o) {
  std::vector<PhotoView> views;
  for (size_t i = 0; i < o.images.size(); ++i) {
    PhotoView v;
    v.image = o.images[i];
    if (!o.mattes.empty()) v.matte = o.mattes[i];
    v.theta_deg = o.angles[i];
    if (!o.phis.empty()) v.phi_deg = o.phis[i];
    if (!(v.theta_deg >= 0 && v.theta_deg <= 180))
      throw UsageError("--angles: expected angles in [0, 180] degrees, got " + compact_number(v.theta_deg));
    if (!(v.phi_deg >= 0 && v.phi_deg <= 360))
      throw UsageError("--phi: expected azimuths in [0, 360] degrees, got " + compact_number(v.phi_deg));
    views.push_back(v);
  }
  return views;
}

void run(const UnitFromPhotosOptions& o) {
  check_counts(o);
  std::vector<std::filesystem::path> inputs(o.images.begin(), o.images.end());
  inputs.insert(inputs.end(), o.mattes.begin(), o.mattes.end());
  note_inputs(inputs);
  check_output_unit(o.out);
  PhotoUnitOptions opt;
  opt.photos = photo_views(o);
  opt.anisotropic = !o.phis.empty();
  opt.key = o.key;
  opt.size = o.size;
  if (!o.root.empty()) opt.root = Vec2(o.root[0], o.root[1]);
  std::filesystem::path folder = std::filesystem::absolute(o.out).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();
  opt.name = o.name.empty() ? folder.filename().string() : o.name;
  const MaterialUnit u = unit_from_photos(opt);
  save_unit(u, o.out);
  std::printf("wrote %s: %s unit %s, %zu views of %dx%d\n", o.out.c_str(), unit_kind_name(u.kind),
              u.name.c_str(), u.views.size(), u.views[0].image.width(), u.views[0].image.height());
  for (const UnitView& v : u.views)
    std::printf("  %s: crop %dx%d at (%d, %d), root (%.3f, %.3f)\n", v.source.c_str(), v.crop.w, v.crop.h,
                v.crop.x, v.crop.y, v.root.x, v.root.y);
}

void register_unit_from_photos(CLI::App& unit) {
  static UnitFromPhotosOptions o;
  auto* sub = unit.add_subcommand("from-photos", "Make a material unit from photographs of the material");
  sub->add_option("IMAGE", o.images, "Photographs, one per view")->required();
  sub->add_option("--angles", o.angles, "View angle theta of each photograph, degrees")
      ->delimiter(',')
      ->required();
  sub->add_option("--phi", o.phis, "Azimuth of each photograph, degrees: makes an anisotropic unit")
      ->delimiter(',');
  sub->add_option("--matte", o.mattes, "Alpha matte of each photograph (instead of keying)");
  sub->add_option("--key", o.key,
                  "Backdrop keying: auto (from the border), alpha (the picture's own) or #rrggbb");
  sub->add_option("--size", o.size, "Output image height in pixels");
  sub->add_option("--root", o.root,
                  "Root position X,Y as fractions of the picture (x from the left, y from the top)")
      ->delimiter(',')
      ->expected(2);
  sub->add_option("--name", o.name, "The unit's name (empty: the output folder's name)");
  sub->add_option("-o,--output", o.out, "Output unit folder (an existing unit is replaced only with --force)")
      ->required();
  add_common_options(*sub);
  add_force_option(*sub);
  sub->callback([] { run(o); });
}

// ---- unit sheet

struct UnitSheetOptions {
  std::vector<std::string> dirs;
  std::string out;
  ContactSheetOptions sheet;  // --height and --columns land here directly
  bool no_roots = false;
};

void run(const UnitSheetOptions& o) {
  ContactSheetOptions opt = o.sheet;
  opt.mark_roots = !o.no_roots;
  check_output_file(o.out, {".png", ".exr"}, Replace::Yes);
  std::vector<MaterialUnit> units;
  for (const std::string& d : o.dirs) units.push_back(load_unit(d));
  check_output_file(o.out, {".png", ".exr"}, Replace::Yes);  // again, now the units' images are known
  std::vector<const MaterialUnit*> ptrs;
  for (const MaterialUnit& u : units) ptrs.push_back(&u);
  const Image sheet = make_contact_sheet(ptrs, opt);
  write_image(o.out, sheet);
  std::printf("wrote %s: %dx%d, %zu units\n", o.out.c_str(), sheet.width(), sheet.height(), units.size());
}

void register_unit_sheet(CLI::App& unit) {
  static UnitSheetOptions o;
  auto* sub = unit.add_subcommand("sheet", "Draw a contact sheet of material units (all views)");
  sub->add_option("DIR", o.dirs, "Material unit folders, one row each")->required();
  sub->add_option("-o,--output", o.out, "Output image (.png or .exr)")->required();
  sub->add_option("--height", o.sheet.cell_height, "Height of each view, pixels")->check(CLI::Range(8, 2048));
  sub->add_option("--columns", o.sheet.columns, "Views per line before a row wraps")
      ->check(CLI::Range(1, 1000));
  sub->add_flag("--no-roots", o.no_roots, "Do not mark the roots");
  sub->callback([] { run(o); });
}

// ---- unit compare

struct UnitCompareOptions {
  std::string a, b;
  bool json = false;
};

void print_json(const UnitComparison& c) {
  nlohmann::ordered_json j;
  j["matte_iou"] = c.matte_iou;
  j["view_gray_log"] = c.view_gray_log;
  j["contrast_log"] = c.contrast_log;
  j["profile_l1"] = c.profile_l1;
  j["views"] = nlohmann::ordered_json::array();
  for (const UnitViewComparison& v : c.views)
    j["views"].push_back({{"view_a", v.view_a},
                          {"view_b", v.view_b},
                          {"theta_deg", v.theta_deg},
                          {"phi_deg", v.phi_deg},
                          {"matte_iou", v.matte_iou},
                          {"coverage_ratio", v.coverage_ratio},
                          {"view_gray_ratio", v.view_gray_ratio},
                          {"contrast_a", v.contrast_a},
                          {"contrast_b", v.contrast_b},
                          {"profile_a", v.profile_a},
                          {"profile_b", v.profile_b},
                          {"profile_l1", v.profile_l1}});
  std::printf("%s\n", j.dump(2).c_str());
}

void run(const UnitCompareOptions& o) {
  const UnitComparison c = compare_units(load_unit(o.a), load_unit(o.b), o.b);
  if (o.json) return print_json(c);
  std::printf("A: %s\nB: %s\n", o.a.c_str(), o.b.c_str());
  std::printf("  theta    phi  matte IoU  coverage A/B  view gray A/B  contrast A  contrast B  profile L1\n");
  for (const UnitViewComparison& v : c.views)
    std::printf("  %5.1f  %5.1f  %9.3f  %12.3f  %13.3f  %10.3f  %10.3f  %10.3f\n", v.theta_deg, v.phi_deg,
                v.matte_iou, v.coverage_ratio, v.view_gray_ratio, v.contrast_a, v.contrast_b, v.profile_l1);
  std::printf("mean: matte IoU %.3f, |log view gray| %.3f, |log contrast| %.3f, profile L1 %.3f\n",
              c.matte_iou, c.view_gray_log, c.contrast_log, c.profile_l1);
}

void register_unit_compare(CLI::App& unit) {
  static UnitCompareOptions o;
  auto* sub = unit.add_subcommand(
      "compare",
      "Compare two material units view by view (mattes, the gray's view dependence, contrast, profile)");
  sub->add_option("A", o.a, "Material unit folder (each of its views is compared)")->required();
  sub->add_option("B", o.b, "Material unit folder with views in the same directions")->required();
  sub->add_flag("--json", o.json, "Print the comparison as JSON");
  sub->callback([] { run(o); });
}

// ---- unit: the parent command, which only holds its sub-subcommands

void register_unit(CLI::App& app) {
  auto* unit = app.add_subcommand("unit", "Material units: info, synth, from-photos, sheet, compare");
  unit->require_subcommand(1);
  register_unit_info(*unit);
  register_unit_synth(*unit);
  register_unit_from_photos(*unit);
  register_unit_sheet(*unit);
  register_unit_compare(*unit);
}

Registration reg(40, register_unit);

}  // namespace

}  // namespace pelt::cli
