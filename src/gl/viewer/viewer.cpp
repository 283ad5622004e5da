#include <pelt/gl/viewer.h>

#include <pelt/core/error.h>
#include <pelt/gl/context.h>
#include <pelt/gl/gl_frame_renderer.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/scene/scene.h>

#include "light_panel.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace fs = std::filesystem;

namespace pelt::gl {

namespace {

std::string g_glfw_error;
void on_glfw_error(int code, const char* what) {
  g_glfw_error = std::string(what ? what : "?") + " (GLFW error " + std::to_string(code) + ")";
}

// The orbit: azimuth and elevation around the scene camera's target, at a distance.
struct Orbit {
  float azimuth = 0, elevation = 10, distance = 1, base_distance = 1;
  bool dragging = false;
  double last_x = 0, last_y = 0;
  bool screenshot = false, toggle_panel = false;
  void zoom(float factor) {
    distance = std::clamp(distance * factor, 0.05f * base_distance, 20.0f * base_distance);
  }
};

// GLFW input callbacks, installed before ImGui's (which chains to them); they ignore input the
// panel takes.
void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard) return;
  Orbit& o = *static_cast<Orbit*>(glfwGetWindowUserPointer(w));
  switch (key) {
    case GLFW_KEY_LEFT:
      o.azimuth += 5;
      break;
    case GLFW_KEY_RIGHT:
      o.azimuth -= 5;
      break;
    case GLFW_KEY_UP:
      o.elevation = std::min(89.0f, o.elevation + 5);
      break;
    case GLFW_KEY_DOWN:
      o.elevation = std::max(-89.0f, o.elevation - 5);
      break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      o.zoom(0.9f);
      break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      o.zoom(1 / 0.9f);
      break;
    case GLFW_KEY_S:
      if (action == GLFW_PRESS) o.screenshot = true;
      break;
    case GLFW_KEY_H:
      if (action == GLFW_PRESS) o.toggle_panel = true;
      break;
    case GLFW_KEY_Q:
    case GLFW_KEY_ESCAPE:
      glfwSetWindowShouldClose(w, GLFW_TRUE);
      break;
    default:
      break;
  }
}

void on_scroll(GLFWwindow* w, double, double dy) {
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse) return;
  static_cast<Orbit*>(glfwGetWindowUserPointer(w))->zoom(std::pow(0.9f, float(dy)));
}

// The framebuffer's back buffer as a linear RGBA image (top row first).
Image read_window(int w, int h) {
  std::vector<unsigned char> px(size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  Image out(w, h, 4);
  for (int y = 0; y < h; ++y) {
    const unsigned char* row = px.data() + size_t(h - 1 - y) * w * 4;
    for (int x = 0; x < w; ++x) {
      float* o = out.pixel(x, y);
      for (int c = 0; c < 3; ++c) o[c] = srgb8_to_linear(row[x * 4 + c]);
      o[3] = 1.0f;
    }
  }
  return out;
}

fs::path next_screenshot(const fs::path& dir) {
  for (int i = 1; i < 10000; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "pelt-view-%03d.png", i);
    if (!fs::exists(dir / name)) return dir / name;
  }
  return dir / "pelt-view.png";
}

// The panel's fur settings (those that need a unit).
struct FurPanel {
  int count;
  float size, elevation, jitter;
  std::vector<float> thresholds;
  int composite;
  explicit FurPanel(const SceneDesc& d)
      : count(int(d.sampling.count)),
        size(d.micropolygons.size),
        elevation(d.tilt.elevation_deg),
        jitter(d.tilt.jitter_deg),
        thresholds(d.pattern.thresholds),
        composite(d.composite == CompositeMode::PerImage ? 1 : 0) {}
};

void draw_fur_panel(Scene& scene, FurPanel& p) {
  ImGui::SliderInt("count", &p.count, 100, 500000, "%d", ImGuiSliderFlags_Logarithmic);
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    SamplingDesc sd = scene.desc().sampling;
    sd.count = p.count;
    scene.resample(sd, scene.desc().tilt);
  }
  if (ImGui::SliderFloat("size", &p.size, 0.005f, 0.2f, "%.3f x length", ImGuiSliderFlags_Logarithmic))
    scene.set_micropolygon_size(p.size);
  bool retilt = false;
  ImGui::SliderFloat("tilt elevation", &p.elevation, 0.0f, 90.0f, "%.0f deg");
  retilt |= ImGui::IsItemDeactivatedAfterEdit();
  ImGui::SliderFloat("tilt jitter", &p.jitter, 0.0f, 45.0f, "%.0f deg");
  retilt |= ImGui::IsItemDeactivatedAfterEdit();
  if (retilt) {
    TiltDesc td = scene.desc().tilt;
    td.elevation_deg = p.elevation, td.jitter_deg = p.jitter;
    scene.resample(scene.desc().sampling, td);
  }
  std::vector<float>& thr = p.thresholds;
  ImGui::Text("alpha thresholds (%zu)", thr.size());
  for (size_t k = 0; k < thr.size(); ++k) {
    ImGui::PushID(int(k));
    ImGui::SliderFloat("##thr", &thr[k], 0.01f, 1.0f, "%.2f");
    ImGui::PopID();
  }
  if (ImGui::Button("fewer") && thr.size() > 1) thr.pop_back();
  ImGui::SameLine();
  if (ImGui::Button("more") && thr.size() < kMaxThresholds) thr.push_back(thr.back());
  scene.set_thresholds(thr);
  ImGui::RadioButton("per pixel", &p.composite, 0);
  ImGui::SameLine();
  ImGui::RadioButton("per image", &p.composite, 1);
  scene.set_composite(p.composite == 1 ? CompositeMode::PerImage : CompositeMode::PerPixel);
}

// The key light, the environment, shadows, the bounce and the curved horizon (docs/scene.md,
// "Light on a curved body"); an image that cannot be read is reported in
// `status` and the previous lights are kept.
void draw_light_panel(Scene& scene, LightPanel& p, std::string& status) {
  bool changed = false;
  if (p.key < p.base.size()) {
    float az = p.key_az, el = p.key_el;
    bool moved = ImGui::SliderFloat("light azimuth", &az, -180.0f, 180.0f, "%.0f deg");
    moved |= ImGui::SliderFloat("light elevation", &el, -89.0f, 89.0f, "%.0f deg");
    if (moved) p.set_key(az, el), changed = true;
  }
  if (ImGui::BeginCombo("environment", LightPanel::kEnvNames[p.env])) {
    for (int k = 0; k < LightPanel::kEnvCount; ++k) {
      if (!p.available(k)) continue;
      if (ImGui::Selectable(LightPanel::kEnvNames[k], k == p.env) && k != p.env) p.env = k, changed = true;
    }
    ImGui::EndCombo();
  }
  changed |= ImGui::SliderFloat("env rotation", &p.rotation_deg, -180.0f, 180.0f, "%.0f deg");
  changed |= ImGui::SliderFloat("env intensity", &p.intensity, 0.0f, 4.0f, "%.2f");
  if (ImGui::Checkbox("shadows", &p.shadows)) scene.set_shadows_enabled(p.shadows);
  ImGui::SameLine();
  if (ImGui::Checkbox("fur shadows", &p.fur_shadows)) scene.set_fur_shadows(p.fur_shadows);
  if (ImGui::Checkbox("bounce", &p.bounce)) scene.set_bounce_enabled(p.bounce);
  ImGui::SameLine();
  if (ImGui::Checkbox("curved horizon", &p.curved_horizon)) scene.set_curved_horizon(p.curved_horizon);
  if (!changed) return;
  try {
    scene.set_lights(p.lights());
  } catch (const InputError& e) {
    status = e.what();
    p.env = LightPanel::Scene;
    scene.set_lights(p.lights());
  }
}

// Left-button drag orbits, unless the panel takes the mouse.
void drag_orbit(GLFWwindow* win, Orbit& orbit) {
  double mx, my;
  glfwGetCursorPos(win, &mx, &my);
  const bool down = glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
  if (down && !orbit.dragging && !ImGui::GetIO().WantCaptureMouse) orbit.dragging = true;
  if (!down) orbit.dragging = false;
  if (orbit.dragging) {
    orbit.azimuth -= 0.3f * float(mx - orbit.last_x);
    orbit.elevation = std::clamp(orbit.elevation + 0.3f * float(my - orbit.last_y), -89.0f, 89.0f);
  }
  orbit.last_x = mx, orbit.last_y = my;
}

// The orbit that starts where the scene's camera is, and the camera description it moves.
void start_orbit(const Scene& scene, const ViewerOptions& o, Orbit& orbit, CameraDesc& view_camera) {
  const SceneDesc& desc = scene.desc();
  view_camera = desc.camera;
  const Camera c0 = scene.camera(o.width, o.height);
  const Vec3 d = c0.eye - c0.target;
  orbit.distance = glm::length(d);
  const Vec3 up = glm::normalize(desc.camera.up);
  const float el = std::asin(std::clamp(glm::dot(d, up) / orbit.distance, -1.0f, 1.0f));
  orbit.elevation = degrees(el);
  // Azimuth as make_camera measures it: from the reference forward towards the reference right.
  Vec3 ref_fwd = std::abs(up.z) < 0.9f ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  ref_fwd = glm::normalize(ref_fwd - glm::dot(ref_fwd, up) * up);
  const Vec3 ref_right = glm::cross(up, ref_fwd);
  orbit.azimuth = degrees(std::atan2(glm::dot(d, ref_right), glm::dot(d, ref_fwd)));
  view_camera.target = c0.target;
  orbit.base_distance = orbit.distance;
}

// What the viewer's loop keeps from frame to frame.
struct ViewerState {
  Scene& scene;
  const ViewerOptions& o;
  GlFrameRenderer& gl;
  const DriverInfo& driver;
  Orbit& orbit;
  CameraDesc view_camera;
  FurPanel fur;
  LightPanel light;
  bool show_panel;
  double gpu_ms = 0;
  std::string status;
  int frame = 0;

  Camera camera_for(int w, int h) const {
    CameraDesc cd = view_camera;
    cd.eye.reset();
    cd.azimuth_deg = orbit.azimuth;
    cd.elevation_deg = orbit.elevation;
    cd.distance = orbit.distance;
    return scene.camera(cd, w, h);
  }
  void save(const fs::path& path, int w, int h) {
    write_png(path, read_window(w, h));
    status = "saved " + path.string();
    std::printf("pelt view: saved %s (%dx%d)\n", path.string().c_str(), w, h);
    std::fflush(stdout);
  }
};

void draw_panel(ViewerState& v) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_Always);
  ImGui::Begin("pelt", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
  ImGui::PushItemWidth(160);
  ImGui::Text("%.1f fps  (GPU frame %.1f ms)", ImGui::GetIO().Framerate, v.gpu_ms);
  ImGui::TextWrapped("%s", v.driver.renderer.c_str());
  ImGui::Text("%zu points, %zu micropolygons", v.scene.points().size(), v.gl.gpu().last_micropolygons());
  ImGui::Separator();
  if (v.scene.unit()) draw_fur_panel(v.scene, v.fur);
  draw_light_panel(v.scene, v.light, v.status);
  ImGui::Separator();
  ImGui::TextWrapped("drag: orbit, wheel: zoom, arrows: orbit, S: screenshot, H: panel, Q: quit");
  if (!v.status.empty()) ImGui::TextWrapped("%s", v.status.c_str());
  ImGui::PopItemWidth();
  ImGui::End();
}

// One turn of the loop: input, the panel, the frame, the screenshot.
void viewer_frame(GLFWwindow* win, ViewerState& v) {
  glfwPollEvents();
  drag_orbit(win, v.orbit);
  if (v.orbit.toggle_panel) v.show_panel = !v.show_panel, v.orbit.toggle_panel = false;
  v.orbit.azimuth += v.o.orbit_step_deg;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (v.show_panel) draw_panel(v);
  ImGui::Render();
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(win, &fw, &fh);
  if (fw > 0 && fh > 0) {
    FrameTimings t;
    v.gl.draw(v.camera_for(fw, fh), &t, false);
    v.gpu_ms = t.total_ms;
    const Vec4 bg = v.scene.desc().image.background;
    v.gl.gpu().present(fw, fh, Vec3(bg) * bg.w + Vec3(0.5f) * (1 - bg.w));
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    ++v.frame;
    if (v.orbit.screenshot) {
      v.orbit.screenshot = false;
      v.save(next_screenshot(v.o.screenshot_dir), fw, fh);
    }
    if (v.o.frames > 0 && v.frame >= v.o.frames) {
      if (!v.o.screenshot.empty()) v.save(v.o.screenshot, fw, fh);
      glfwSetWindowShouldClose(win, GLFW_TRUE);
    }
  }
  glfwSwapBuffers(win);
}

// Said first, before the scene is loaded, and as what it is (not as a missing OpenGL driver).
void require_display() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if (!((x11 && *x11) || (wayland && *wayland)))
    throw std::runtime_error(
        "DISPLAY: not set, so there is no display to open a window on (pelt view needs one; run it in a "
        "desktop session or under xvfb-run, or use pelt render, which needs none)");
}

void init_glfw() {
  glfwSetErrorCallback(on_glfw_error);
  if (glfwInit()) return;
  const char* x11 = std::getenv("DISPLAY");
  const std::string which = x11 && *x11 ? "DISPLAY=" + std::string(x11)
                                        : "WAYLAND_DISPLAY=" + std::string(std::getenv("WAYLAND_DISPLAY"));
  throw std::runtime_error(which + ": cannot open the display: " + g_glfw_error);
}

GLFWwindow* open_window(const ViewerOptions& o, const std::string& title) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* win = glfwCreateWindow(o.width, o.height, title.c_str(), nullptr, nullptr);
  if (!win) throw GlUnavailable("cannot open an OpenGL 4.3 window: " + g_glfw_error);
  glfwMakeContextCurrent(win);
  glfwSwapInterval(o.frames > 0 ? 0 : 1);
  glfwSetKeyCallback(win, on_key);
  glfwSetScrollCallback(win, on_scroll);
  return win;
}

// The loop, with everything GL-side alive only inside it (it dies while the context is current).
void run_loop(GLFWwindow* win, Scene& scene, const ViewerOptions& o, Orbit& orbit, const DriverInfo& driver) {
  GlFrameRenderer gl(scene, GlFrameRenderer::CurrentContext{});
  ViewerState v{scene,
                o,
                gl,
                driver,
                orbit,
                {},
                FurPanel(scene.desc()),
                LightPanel(scene.desc(), bundled_environment_path(), o.environment),
                !o.hide_panel};
  start_orbit(scene, o, orbit, v.view_camera);
  // Frame rate over the run, the first two frames (shader compilation) left out.
  using Clock = std::chrono::steady_clock;
  Clock::time_point fps_start;
  while (!glfwWindowShouldClose(win)) {
    viewer_frame(win, v);
    if (v.frame == 2) fps_start = Clock::now();
  }
  if (v.frame > 2) {
    const double s = std::chrono::duration<double>(Clock::now() - fps_start).count();
    std::printf("pelt view: %d frames at %dx%d, %.2f fps (%s)\n", v.frame, o.width, o.height,
                double(v.frame - 2) / s, driver.renderer.c_str());
  }
}

}  // namespace

void run_viewer(const ViewerOptions& o) {
  require_display();
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : o.scene;
  const SceneDesc desc = parse_scene(scene_path, o.sets);
  if (!o.screenshot.empty()) refuse_if_input(o.screenshot);
  if (!o.environment.empty()) read_image(o.environment);  // a bad image is an error before any window
  // The panel edits the scene through its setters, which re-derive what depends on the value
  // changed; the GL renderer picks the changes up before each frame.
  Scene scene(desc);

  init_glfw();
  struct GlfwGuard {
    ~GlfwGuard() { glfwTerminate(); }
  } glfw_guard;
  GLFWwindow* win = open_window(o, "pelt view: " + scene_path.filename().string());
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{win};
  Orbit orbit;
  glfwSetWindowUserPointer(win, &orbit);
  const DriverInfo driver = current_driver();

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's folder
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(win, true);
  ImGui_ImplOpenGL3_Init("#version 430");
  struct ImGuiGuard {
    ~ImGuiGuard() {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
    }
  } imgui_guard;
  run_loop(win, scene, o, orbit, driver);
}

}  // namespace pelt::gl
