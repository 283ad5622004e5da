#include <pelt/gl/viewer.h>

#include <pelt/core/error.h>
#include <pelt/gl/context.h>
#include <pelt/gl/gl_frame_renderer.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/scene/scene.h>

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

}  // namespace

void run_viewer(const ViewerOptions& o) {
  // A window needs a display: said first, before the scene is loaded, and as what it is (not as
  // a missing OpenGL driver).
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  const bool has_display = (x11 && *x11) || (wayland && *wayland);
  if (!has_display)
    throw std::runtime_error(
        "DISPLAY: not set, so there is no display to open a window on (pelt view needs one; run it in a "
        "desktop session or under xvfb-run, or use pelt render, which needs none)");
  const fs::path scene_path = o.scene.empty() ? default_scene_path() : o.scene;
  const SceneDesc desc = parse_scene(scene_path, o.sets);
  if (!o.screenshot.empty()) refuse_if_input(o.screenshot);
  // The panel edits the scene through its setters, which re-derive what depends on the value
  // changed; the GL renderer picks the changes up before each frame.
  Scene scene(desc);

  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    const std::string which =
        x11 && *x11 ? "DISPLAY=" + std::string(x11) : "WAYLAND_DISPLAY=" + std::string(wayland);
    throw std::runtime_error(which + ": cannot open the display: " + g_glfw_error);
  }
  struct GlfwGuard {
    ~GlfwGuard() { glfwTerminate(); }
  } glfw_guard;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const std::string title = "pelt view: " + scene_path.filename().string();
  GLFWwindow* win = glfwCreateWindow(o.width, o.height, title.c_str(), nullptr, nullptr);
  if (!win) throw GlUnavailable("cannot open an OpenGL 4.3 window: " + g_glfw_error);
  struct WindowGuard {
    GLFWwindow* w;
    ~WindowGuard() { glfwDestroyWindow(w); }
  } window_guard{win};
  glfwMakeContextCurrent(win);
  glfwSwapInterval(o.frames > 0 ? 0 : 1);
  Orbit orbit;
  glfwSetWindowUserPointer(win, &orbit);
  glfwSetKeyCallback(win, on_key);
  glfwSetScrollCallback(win, on_scroll);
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

  // Everything GL-side lives in this scope so it dies while the context is current.
  {
    GlFrameRenderer gl(scene, GlFrameRenderer::CurrentContext{});
    CameraDesc view_camera = desc.camera;  // the orbit's: the scene's camera, moved by the input
    {
      // Start where the scene's camera is.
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
    }
    orbit.base_distance = orbit.distance;

    // Panel state.
    int count = int(desc.sampling.count);
    float size = desc.micropolygons.size;
    float elevation = desc.tilt.elevation_deg, jitter = desc.tilt.jitter_deg;
    std::vector<float> thresholds = desc.pattern.thresholds;
    int composite = desc.composite == CompositeMode::PerImage ? 1 : 0;
    std::vector<LightDesc> lights = desc.lights;
    float light_az = 0, light_el = 45;
    // The panel turns the first light that has a direction (an environment has none).
    size_t key = 0;
    while (key < lights.size() && lights[key].type == LightType::Environment) ++key;
    if (key < lights.size()) {
      const Vec3 l = glm::normalize(lights[key].direction);
      light_el = degrees(std::asin(std::clamp(l.y, -1.0f, 1.0f)));
      light_az = degrees(std::atan2(l.x, l.z));
    }
    bool show_panel = !o.hide_panel;
    double gpu_ms = 0;
    std::string status;

    auto camera_for = [&](int w, int h) {
      CameraDesc cd = view_camera;
      cd.eye.reset();
      cd.azimuth_deg = orbit.azimuth;
      cd.elevation_deg = orbit.elevation;
      cd.distance = orbit.distance;
      return scene.camera(cd, w, h);
    };
    auto save = [&](const fs::path& path, int w, int h) {
      write_png(path, read_window(w, h));
      status = "saved " + path.string();
      std::printf("pelt view: saved %s (%dx%d)\n", path.string().c_str(), w, h);
      std::fflush(stdout);
    };

    int frame = 0;
    // Frame rate over the run, the first two frames (shader compilation) left out.
    using Clock = std::chrono::steady_clock;
    Clock::time_point fps_start;
    while (!glfwWindowShouldClose(win)) {
      glfwPollEvents();
      ImGuiIO& io = ImGui::GetIO();

      // Input: mouse drag orbits (keys and wheel arrive through the callbacks).
      double mx, my;
      glfwGetCursorPos(win, &mx, &my);
      const bool down = glfwGetMouseButton(win, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
      if (down && !orbit.dragging && !io.WantCaptureMouse) orbit.dragging = true;
      if (!down) orbit.dragging = false;
      if (orbit.dragging) {
        orbit.azimuth -= 0.3f * float(mx - orbit.last_x);
        orbit.elevation = std::clamp(orbit.elevation + 0.3f * float(my - orbit.last_y), -89.0f, 89.0f);
      }
      orbit.last_x = mx, orbit.last_y = my;
      if (orbit.toggle_panel) show_panel = !show_panel, orbit.toggle_panel = false;
      orbit.azimuth += o.orbit_step_deg;

      // The panel.
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      if (show_panel) {
        ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Always);
        ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_Always);
        ImGui::Begin("pelt", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize);
        ImGui::PushItemWidth(160);
        ImGui::Text("%.1f fps  (GPU frame %.1f ms)", io.Framerate, gpu_ms);
        ImGui::TextWrapped("%s", driver.renderer.c_str());
        ImGui::Text("%zu points, %zu micropolygons", scene.points().size(), gl.gpu().last_micropolygons());
        ImGui::Separator();
        if (scene.unit()) {
          ImGui::SliderInt("count", &count, 100, 500000, "%d", ImGuiSliderFlags_Logarithmic);
          if (ImGui::IsItemDeactivatedAfterEdit()) {
            SamplingDesc sd = scene.desc().sampling;
            sd.count = count;
            scene.resample(sd, scene.desc().tilt);
          }
          if (ImGui::SliderFloat("size", &size, 0.005f, 0.2f, "%.3f x length", ImGuiSliderFlags_Logarithmic))
            scene.set_micropolygon_size(size);
          bool retilt = false;
          ImGui::SliderFloat("tilt elevation", &elevation, 0.0f, 90.0f, "%.0f deg");
          retilt |= ImGui::IsItemDeactivatedAfterEdit();
          ImGui::SliderFloat("tilt jitter", &jitter, 0.0f, 45.0f, "%.0f deg");
          retilt |= ImGui::IsItemDeactivatedAfterEdit();
          if (retilt) {
            TiltDesc td = scene.desc().tilt;
            td.elevation_deg = elevation, td.jitter_deg = jitter;
            scene.resample(scene.desc().sampling, td);
          }
          ImGui::Text("alpha thresholds (%zu)", thresholds.size());
          for (size_t k = 0; k < thresholds.size(); ++k) {
            ImGui::PushID(int(k));
            ImGui::SliderFloat("##thr", &thresholds[k], 0.01f, 1.0f, "%.2f");
            ImGui::PopID();
          }
          if (ImGui::Button("fewer") && thresholds.size() > 1) thresholds.pop_back();
          ImGui::SameLine();
          if (ImGui::Button("more") && thresholds.size() < kMaxThresholds)
            thresholds.push_back(thresholds.back());
          scene.set_thresholds(thresholds);
          ImGui::RadioButton("per pixel", &composite, 0);
          ImGui::SameLine();
          ImGui::RadioButton("per image", &composite, 1);
          scene.set_composite(composite == 1 ? CompositeMode::PerImage : CompositeMode::PerPixel);
        }
        if (key < lights.size()) {
          bool moved = ImGui::SliderFloat("light azimuth", &light_az, -180.0f, 180.0f, "%.0f deg");
          moved |= ImGui::SliderFloat("light elevation", &light_el, -89.0f, 89.0f, "%.0f deg");
          if (moved) {
            const float a = radians(light_az), e = radians(light_el);
            lights[key].type = LightType::Directional;
            lights[key].direction = Vec3(std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a));
            scene.set_lights(lights);
          }
        }
        ImGui::Separator();
        ImGui::TextWrapped("drag: orbit, wheel: zoom, arrows: orbit, S: screenshot, H: panel, Q: quit");
        if (!status.empty()) ImGui::TextWrapped("%s", status.c_str());
        ImGui::PopItemWidth();
        ImGui::End();
      }
      ImGui::Render();

      // The frame.
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(win, &fw, &fh);
      if (fw > 0 && fh > 0) {
        FrameTimings t;
        gl.draw(camera_for(fw, fh), &t, false);
        gpu_ms = t.total_ms;
        const Vec4 bg = desc.image.background;
        gl.gpu().present(fw, fh, Vec3(bg) * bg.w + Vec3(0.5f) * (1 - bg.w));
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        ++frame;
        if (frame == 2) fps_start = Clock::now();
        if (orbit.screenshot) {
          orbit.screenshot = false;
          save(next_screenshot(o.screenshot_dir), fw, fh);
        }
        if (o.frames > 0 && frame >= o.frames) {
          if (!o.screenshot.empty()) save(o.screenshot, fw, fh);
          glfwSetWindowShouldClose(win, GLFW_TRUE);
        }
      }
      glfwSwapBuffers(win);
    }
    if (frame > 2) {
      const double s = std::chrono::duration<double>(Clock::now() - fps_start).count();
      std::printf("pelt view: %d frames at %dx%d, %.2f fps (%s)\n", frame, o.width, o.height,
                  double(frame - 2) / s, driver.renderer.c_str());
    }
  }
}

}  // namespace pelt::gl
