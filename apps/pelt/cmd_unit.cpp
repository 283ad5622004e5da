// pelt unit ...: material units (paper §4.1) — inspect, synthesise, make from photographs,
// contact sheets.
#include <pelt/core/error.h>
#include <pelt/core/math.h>
#include <pelt/core/text.h>
#include <pelt/io/image_io.h>
#include <pelt/material/contact_sheet.h>
#include <pelt/material/unit_photos.h>
#include <pelt/material/unit_storage.h>
#include <pelt/material/unit_synth.h>

#include "commands.h"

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
  std::printf("memory: %.1f KiB of mipmaps\n", double(u.texture.memory_bytes()) / 1024.0);
}

void register_unit(CLI::App& app) {
  auto* unit = app.add_subcommand("unit", "Material units: info, synth, from-photos, sheet");
  unit->require_subcommand(1);

  {
    auto* sub = unit->add_subcommand("info", "Print a material unit's views and image sizes");
    static std::string dir;
    sub->add_option("DIR", dir, "Material unit folder (holding unit.json)")->required();
    sub->callback([] { print_unit(load_unit(dir), dir); });
  }

  {
    auto* sub = unit->add_subcommand("synth", "Render a material unit from a procedural strand model");
    static std::string preset = "fur", out;
    static UnitSynthOptions opt;
    static std::vector<float> angles{160, 130, 90, 40, 10}, phis;
    add_preset_option(*sub, preset);
    sub->add_option("--angles", angles, "View angles theta in degrees (angle between tilt and view)")
        ->delimiter(',');
    sub->add_option("--phi", phis, "Azimuths in degrees: makes an anisotropic unit with every theta x phi")
        ->delimiter(',');
    sub->add_option("--size", opt.size, "Image height in pixels");
    sub->add_option("--seed", opt.seed, "Random seed of the strand model");
    sub->add_option("--supersampling", opt.supersampling, "Subpixels per pixel side");
    sub->add_option("--name", opt.name, "The unit's name (empty: the preset's)");
    sub->add_option("-o,--output", out, "Output unit folder (an existing unit is replaced only with --force)")
        ->required();
    add_common_options(*sub);
    add_force_option(*sub);
    sub->callback([] {
      check_output_unit(out);
      opt.preset = parse_strand_preset(preset);
      opt.thetas_deg = angles;
      opt.phis_deg = phis;
      const auto t0 = std::chrono::steady_clock::now();
      const MaterialUnit u = synth_unit(opt);
      save_unit(u, out);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("wrote %s: %s unit %s, %zu views of %dx%d, in %.2f s\n", out.c_str(),
                  unit_kind_name(u.kind), u.name.c_str(), u.views.size(), u.views[0].image.width(),
                  u.views[0].image.height(), s);
    });
  }

  {
    auto* sub = unit->add_subcommand("from-photos", "Make a material unit from photographs of the material");
    static std::vector<std::string> images, mattes;
    static std::vector<float> angles, phis, root;
    static std::string out, key = "auto", name;
    static int size = 128;
    sub->add_option("IMAGE", images, "Photographs, one per view")->required();
    sub->add_option("--angles", angles, "View angle theta of each photograph, degrees")
        ->delimiter(',')
        ->required();
    sub->add_option("--phi", phis, "Azimuth of each photograph, degrees: makes an anisotropic unit")
        ->delimiter(',');
    sub->add_option("--matte", mattes, "Alpha matte of each photograph (instead of keying)");
    sub->add_option("--key", key,
                    "Backdrop keying: auto (from the border), alpha (the picture's own) or #rrggbb");
    sub->add_option("--size", size, "Output image height in pixels");
    sub->add_option("--root", root,
                    "Root position X,Y as fractions of the picture (x from the left, y from the top)")
        ->delimiter(',')
        ->expected(2);
    sub->add_option("--name", name, "The unit's name (empty: the output folder's name)");
    sub->add_option("-o,--output", out, "Output unit folder (an existing unit is replaced only with --force)")
        ->required();
    add_common_options(*sub);
    add_force_option(*sub);
    sub->callback([] {
      auto count = [](const char* option, size_t n) {
        if (n != images.size())
          throw UsageError(std::string(option) + ": " + std::to_string(n) + " given for " +
                           std::to_string(images.size()) + " pictures (one each)");
      };
      count("--angles", angles.size());
      if (!phis.empty()) count("--phi", phis.size());
      if (!mattes.empty()) count("--matte", mattes.size());
      std::vector<std::filesystem::path> inputs(images.begin(), images.end());
      inputs.insert(inputs.end(), mattes.begin(), mattes.end());
      note_inputs(inputs);
      check_output_unit(out);
      PhotoUnitOptions opt;
      for (size_t i = 0; i < images.size(); ++i) {
        PhotoView v;
        v.image = images[i];
        if (!mattes.empty()) v.matte = mattes[i];
        v.theta_deg = angles[i];
        if (!phis.empty()) v.phi_deg = phis[i];
        if (!(v.theta_deg >= 0 && v.theta_deg <= 180))
          throw UsageError("--angles: expected angles in [0, 180] degrees, got " +
                           compact_number(v.theta_deg));
        if (!(v.phi_deg >= 0 && v.phi_deg <= 360))
          throw UsageError("--phi: expected azimuths in [0, 360] degrees, got " + compact_number(v.phi_deg));
        opt.photos.push_back(v);
      }
      opt.anisotropic = !phis.empty();
      opt.key = key;
      opt.size = size;
      if (!root.empty()) opt.root = Vec2(root[0], root[1]);
      std::filesystem::path o = std::filesystem::absolute(out).lexically_normal();
      if (o.filename().empty()) o = o.parent_path();
      opt.name = name.empty() ? o.filename().string() : name;
      const MaterialUnit u = unit_from_photos(opt);
      save_unit(u, out);
      std::printf("wrote %s: %s unit %s, %zu views of %dx%d\n", out.c_str(), unit_kind_name(u.kind),
                  u.name.c_str(), u.views.size(), u.views[0].image.width(), u.views[0].image.height());
      for (const UnitView& v : u.views)
        std::printf("  %s: crop %dx%d at (%d, %d), root (%.3f, %.3f)\n", v.source.c_str(), v.crop.w, v.crop.h,
                    v.crop.x, v.crop.y, v.root.x, v.root.y);
    });
  }

  {
    auto* sub = unit->add_subcommand("sheet", "Draw a contact sheet of material units (all views)");
    static std::vector<std::string> dirs;
    static std::string out;
    static ContactSheetOptions opt;
    sub->add_option("DIR", dirs, "Material unit folders, one row each")->required();
    sub->add_option("-o,--output", out, "Output image (.png or .exr)")->required();
    sub->add_option("--height", opt.cell_height, "Height of each view, pixels")->check(CLI::Range(8, 2048));
    sub->add_option("--columns", opt.columns, "Views per line before a row wraps")
        ->check(CLI::Range(1, 1000));
    static bool no_roots = false;
    sub->add_flag("--no-roots", no_roots, "Do not mark the roots");
    sub->callback([] {
      opt.mark_roots = !no_roots;
      check_output_file(out, {".png", ".exr"}, Replace::Yes);
      std::vector<MaterialUnit> units;
      for (const std::string& d : dirs) units.push_back(load_unit(d));
      check_output_file(out, {".png", ".exr"}, Replace::Yes);  // again, now the units' images are known
      std::vector<const MaterialUnit*> ptrs;
      for (const MaterialUnit& u : units) ptrs.push_back(&u);
      const Image sheet = make_contact_sheet(ptrs, opt);
      write_image(out, sheet);
      std::printf("wrote %s: %dx%d, %zu units\n", out.c_str(), sheet.width(), sheet.height(), units.size());
    });
  }
}

Registration reg(40, register_unit);

}  // namespace

}  // namespace pelt::cli
