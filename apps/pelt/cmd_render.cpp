// pelt render [SCENE] [-o OUT] [--layers DIR] [--set key=value]... [--backend cpu|gl]
#include <pelt/core/error.h>
#include <pelt/core/progress.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/scene/frame_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include "commands.h"

#include <cstdio>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <vector>

namespace fs = std::filesystem;

namespace pelt::cli {
namespace {

struct RenderOptions {
  std::string scene;
  std::string output = "pelt.png";
  std::string layers;
  std::vector<std::string> sets;
  int width = 0, height = 0;
  std::string backend = "cpu";
};

void run(const RenderOptions& o) {
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : fs::path(o.scene);
  std::vector<std::string> sets = o.sets;
  if (o.width > 0) sets.push_back("image.width=" + std::to_string(o.width));
  if (o.height > 0) sets.push_back("image.height=" + std::to_string(o.height));
  const SceneDesc desc = parse_scene(scene_path, sets);
  // Every output is checked before the (possibly long) loading and render: a known format, an
  // existing folder, not a folder itself, and not one of the inputs (the mesh and BTF files are
  // known now; checked again once the renderer has read the unit's images).
  const fs::path layers = o.layers;
  std::vector<fs::path> outputs{o.output};
  auto check_outputs = [&] {
    for (const fs::path& p : outputs) {
      std::error_code ec;
      if (p.parent_path() == layers && !fs::exists(layers, ec)) {
        refuse_if_input(p);
        continue;  // the layers folder is made after the render
      }
      check_output_file(p, {".png", ".exr"}, Replace::Yes);
    }
  };
  if (!layers.empty()) {
    std::error_code ec;
    if (fs::exists(layers, ec) && !fs::is_directory(layers, ec))
      throw InputError(layers.string(), "exists and is not a folder (--layers names a folder)");
    for (const char* name : {"pattern.png", "pattern.exr", "btf.png", "final.png"})
      outputs.push_back(layers / name);
  }
  std::vector<fs::path> inputs{desc.mesh.path};
  if (!desc.btf.path.empty()) inputs.push_back(desc.btf.path);
  note_inputs(inputs);
  check_outputs();
  const Scene scene(desc, !common().quiet);
  check_outputs();
  Frame f;
  std::string device;
  std::optional<Progress> frame_stage;
  if (!common().quiet)
    frame_stage.emplace("rendering the frame (" + std::to_string(desc.image.width) + "x" +
                            std::to_string(desc.image.height) + ", " + o.backend + ")",
                        0, Progress::Lines::End);
  const Backend backend = *kBackendNames.find(o.backend);  // --backend is checked against the table
  const auto renderer = make_frame_renderer(backend, scene);
  renderer->render(scene.camera(), f);
  if (backend != Backend::Cpu) device = "; " + o.backend + ": " + renderer->device();
  frame_stage.reset();
  // All or nothing: when a later write fails, the files written before it (and a layers folder
  // this run made) are removed again.
  std::vector<fs::path> written;
  bool made_layers = false;
  try {
    write_image(o.output, f.final);
    written.push_back(o.output);
    if (!layers.empty()) {
      std::error_code ec;
      made_layers = !fs::exists(layers, ec);
      fs::create_directories(layers, ec);
      if (ec) throw InputError(layers.string(), "cannot create the layers folder: " + ec.message());
      if (!f.pattern.empty()) {
        // The pattern's gray is a modulation around 1 (unit.normalize), above 1 on the bright
        // strands: the PNG shows it clamped, the EXR holds it exactly.
        write_png(layers / "pattern.png", f.pattern), written.push_back(layers / "pattern.png");
        write_exr(layers / "pattern.exr", f.pattern), written.push_back(layers / "pattern.exr");
      }
      write_png(layers / "btf.png", f.surface), written.push_back(layers / "btf.png");
      write_png(layers / "final.png", f.final), written.push_back(layers / "final.png");
    }
  } catch (...) {
    std::error_code ec;
    for (const fs::path& p : written) fs::remove(p, ec);
    if (made_layers) fs::remove(layers, ec);
    throw;
  }
  if (common().quiet) return;  // -q: nothing on either stream unless something goes wrong
  const FrameTimings& t = f.timings;
  std::printf(
      "pelt: wrote %s (%dx%d, %zu points, %zu micropolygons, %zu thresholds, %s; surface %.1f ms, "
      "build %.1f ms, pattern %.1f ms, composite %.1f ms, total %.1f ms%s)\n",
      o.output.c_str(), f.final.width(), f.final.height(), scene.points().size(), f.micropolygons,
      desc.pattern.thresholds.size(), composite_label(desc.composite).c_str(), t.surface_ms, t.build_ms,
      t.pattern_ms, t.composite_ms, t.total_ms, device.c_str());
}

void register_render(CLI::App& app) {
  static RenderOptions o;
  auto* sub = app.add_subcommand("render", "Render a scene (default: the bundled furry bunny) to PNG or EXR");
  sub->add_option("SCENE", o.scene, "Scene file (JSON); default: examples/bunny_fur.json");
  sub->add_option("-o,--output", o.output, "Output image, .png or .exr (replaced if it exists)");
  sub->add_option(
      "--layers", o.layers,
      "Also write pattern.png (and pattern.exr, unclamped), btf.png and final.png into this folder");
  sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_option("--width", o.width, "Image width (overrides image.width; 0 = the scene's)")
      ->check(CLI::Range(0, 16384));
  sub->add_option("--height", o.height, "Image height (overrides image.height; 0 = the scene's)")
      ->check(CLI::Range(0, 16384));
  add_backend_option(*sub, o.backend);
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(20, register_render);

}  // namespace
}  // namespace pelt::cli
