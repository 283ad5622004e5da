#pragma once
// `pelt view [SCENE]`: the scene in a window (GLFW), rendered every frame by the GL backend,
// with an orbit camera and a Dear ImGui panel.
//
//   drag (left button)      orbit around the target      wheel, + / -    zoom
//   arrow keys              orbit in 5° steps             S               screenshot (PNG)
//   Q, Escape               quit
//
// The panel changes the micropolygon count (resamples the surface), their size, the tilt's
// elevation and jitter (recomputes the tilts), the alpha thresholds, the composite mode, the
// first light's direction, the environment (viewer/light_panel.h: the scene's, none, constant,
// sky, the bundled HDR or `environment`'s image, with rotation and intensity) and shadows on or
// off, and shows the frame rate and the GPU's time per frame.
//
// For automation (tests, docs) `frames` > 0 closes the window after that many frames and writes
// `screenshot` first; `orbit_step_deg` turns the camera by that much each frame.

#include <pelt/scene/viewer.h>

namespace pelt::gl {

using pelt::ViewerOptions;

// Runs the viewer until the window closes (or `frames` have been drawn). Throws GlUnavailable
// when no window with an OpenGL 4.3 context can be opened (no display, no driver). Registered as
// pelt::run_viewer's viewer (scene/viewer.h) wherever the GL module is linked with it.
void run_viewer(const ViewerOptions& options);

}  // namespace pelt::gl
