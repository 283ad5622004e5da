// pelt render [SCENE] [-o OUT] [--layers DIR] [--set key=value]... [--backend cpu|gl]
#include <pelt/core/error.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/io/scene.h>
#include <pelt/render/renderer.h>

#ifdef PELT_HAVE_GL
#include <pelt/gl/context.h>
#include <pelt/gl/gl_renderer.h>
#endif

#include "commands.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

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
  apply_common_options();
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : fs::path(o.scene);
  std::vector<std::string> sets = o.sets;
  if (o.width > 0) sets.push_back("image.width=" + std::to_string(o.width));
  if (o.height > 0) sets.push_back("image.height=" + std::to_string(o.height));
  const SceneDesc desc = parse_scene(scene_path, sets);
  refuse_if_input(o.output);
  Renderer renderer(desc);
  Frame f;
  std::string device;
  if (o.backend == "gl") {
#ifdef PELT_HAVE_GL
    gl::GlContext context;  // throws "no OpenGL 4.x driver found: ..." where there is none
    gl::GlRenderer gpu(gl::gl_scene(renderer));
    f = gpu.render(renderer.camera());
    device = "; gl: " + context.driver().renderer;
#else
    throw std::runtime_error(
        "this pelt was built without the OpenGL backend (--backend gl needs libepoxy-dev)");
#endif
  } else {
    f = renderer.render(renderer.camera());
  }
  if (!o.layers.empty()) {
    const fs::path dir = o.layers;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError(dir.string(), "cannot create the layers folder: " + ec.message());
    if (!f.pattern.empty()) write_png(dir / "pattern.png", f.pattern);
    write_png(dir / "btf.png", f.surface);
    write_png(dir / "final.png", f.final);
  }
  write_image(o.output, f.final);
  if (common().quiet) return;
  const FrameTimings& t = f.timings;
  std::printf(
      "pelt: wrote %s (%dx%d, %zu points, %zu micropolygons, %zu thresholds, %s; surface %.1f ms, "
      "build %.1f ms, pattern %.1f ms, composite %.1f ms, total %.1f ms%s)\n",
      o.output.c_str(), f.final.width(), f.final.height(), renderer.points().size(), f.micropolygons,
      desc.pattern.thresholds.size(), desc.composite == CompositeMode::PerPixel ? "per pixel" : "per image",
      t.surface_ms, t.build_ms, t.pattern_ms, t.composite_ms, t.total_ms, device.c_str());
}

void register_render(CLI::App& app) {
  static RenderOptions o;
  auto* sub = app.add_subcommand("render", "Render a scene (default: the bundled furry bunny) to PNG or EXR");
  sub->add_option("SCENE", o.scene, "Scene file (JSON); default: examples/bunny_fur.json");
  sub->add_option("-o,--output", o.output, "Output image, .png or .exr (default: pelt.png)");
  sub->add_option("--layers", o.layers, "Also write pattern.png, btf.png and final.png into this folder");
  sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_option("--width", o.width, "Image width (overrides image.width)")->check(CLI::Range(1, 16384));
  sub->add_option("--height", o.height, "Image height (overrides image.height)")->check(CLI::Range(1, 16384));
  sub->add_option("--backend", o.backend, "cpu (default) or gl: OpenGL 4.3+, headless through EGL")
      ->check(CLI::IsMember({"cpu", "gl"}));
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(20, register_render);

}  // namespace
}  // namespace pelt::cli
