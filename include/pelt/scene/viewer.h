#pragma once
// `pelt view [SCENE]`: the scene in a window, drawn every frame by a backend, with an orbit camera
// and a panel of settings. The window and its backend live in a module above this one (the GL
// module's viewer, gl/viewer.h), which registers itself here when it is linked, so the command
// line starts the viewer through run_viewer() without knowing how pelt was built.
//
// For automation (tests, docs) `frames` > 0 closes the window after that many frames and writes
// `screenshot` first; `orbit_step_deg` turns the camera by that much each frame.

#include <filesystem>
#include <string>
#include <vector>

namespace pelt {

struct ViewerOptions {
  std::filesystem::path scene;                 // empty: the bundled default scene
  std::vector<std::string> sets;               // --set overrides
  int width = 1024, height = 768;              // window size (the framebuffer may differ on HiDPI screens)
  int frames = 0;                              // > 0: quit after this many frames
  std::filesystem::path screenshot;            // with frames: written after the last frame
  bool hide_panel = false;                     // no panel (the scene alone)
  float orbit_step_deg = 0;                    // camera azimuth step per frame
  std::filesystem::path screenshot_dir = ".";  // where S saves pelt-view-NNN.png
  std::filesystem::path environment;           // an .hdr / .exr image the panel offers as an environment
};

// Runs the registered viewer until its window closes (or `frames` have been drawn). Throws
// std::runtime_error when this pelt was built without one; the viewer itself throws when no
// window can be opened (no display, no driver).
void run_viewer(const ViewerOptions& options);

// Whether a viewer is linked in (for `pelt --version`).
bool have_viewer();

using ViewerFn = void (*)(const ViewerOptions& options);
struct ViewerRegistration {
  explicit ViewerRegistration(ViewerFn fn);
};

}  // namespace pelt
