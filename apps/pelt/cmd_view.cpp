// pelt view [SCENE] [--set key=value]... [--size WxH] [--frames N --screenshot OUT.png]
#include <pelt/core/error.h>
#include <pelt/scene/viewer.h>

#include "commands.h"

#include <stdexcept>

namespace pelt::cli {
namespace {

struct ViewOptions {
  std::string scene;
  std::vector<std::string> sets;
  int width = 1024, height = 768;
  int frames = 0;
  std::string screenshot;
  bool hide_panel = false;
  float orbit_step = 0;
  std::string environment;
};

void run(const ViewOptions& o) {
  if (!o.screenshot.empty() && o.frames <= 0) throw UsageError("--screenshot: needs --frames N");
  if (!o.screenshot.empty()) check_output_file(o.screenshot, {".png"}, Replace::Yes);
  ViewerOptions v;
  v.scene = o.scene;
  v.sets = o.sets;
  v.width = o.width, v.height = o.height;
  v.frames = o.frames;
  v.screenshot = o.screenshot;
  v.hide_panel = o.hide_panel;
  v.orbit_step_deg = o.orbit_step;
  v.environment = o.environment;
  run_viewer(v);  // the viewer linked in (scene/viewer.h), or an error saying there is none
}

void register_view(CLI::App& app) {
  static ViewOptions o;
  auto* sub = app.add_subcommand("view",
                                 "Show a scene in a window (OpenGL): drag to orbit, wheel to zoom, S for a "
                                 "screenshot, a panel of settings");
  sub->add_option("SCENE", o.scene, "Scene file (JSON); default: examples/bunny_fur.json");
  sub->add_option("--set", o.sets, "Override a scene key: key.path=value (repeatable)");
  sub->add_option("--width", o.width, "Window width")->check(CLI::Range(64, 16384));
  sub->add_option("--height", o.height, "Window height")->check(CLI::Range(64, 16384));
  sub->add_option("--frames", o.frames, "Close after N frames (for scripts and tests)")
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--screenshot", o.screenshot, "With --frames: save the last frame to this PNG");
  sub->add_flag("--no-panel", o.hide_panel, "Start with the settings panel hidden (H toggles it)");
  sub->add_option("--orbit-step", o.orbit_step, "Turn the camera by this many degrees per frame");
  sub->add_option("--env", o.environment,
                  "An environment image (.hdr, .exr) the panel offers beside none, constant, sky and the "
                  "bundled HDR");
  add_common_options(*sub);
  sub->callback([] { run(o); });
}

Registration reg(25, register_view);

}  // namespace
}  // namespace pelt::cli
