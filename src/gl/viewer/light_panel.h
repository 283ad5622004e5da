#pragma once
// The viewer's light controls as plain state (no window, no ImGui), so tests can drive them: the
// key light's direction, the environment (the scene's own, none, a constant, a sky, the bundled
// HDR image or an image named on the command line), its rotation and intensity, and shadows on
// or off. lights() turns the state into the scene's "lights" array, which the viewer hands to
// Scene::set_lights; shadows go to Scene::set_shadows_enabled (the fur's opacity maps to
// set_fur_shadows), the bounce and the curved horizon to Scene::set_bounce_enabled and
// set_curved_horizon.

#include <pelt/render/lights.h>
#include <pelt/scene/scene_desc.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace pelt::gl {

struct LightPanel {
  enum Env { Scene = 0, None, Constant, Sky, Bundled, File, kEnvCount };
  static constexpr const char* kEnvNames[kEnvCount] = {"scene's", "none",        "constant",
                                                       "sky",     "bundled HDR", "image file"};

  std::vector<LightDesc> base;  // the scene file's lights
  size_t key = 0;               // the first directional or point light (base.size(): none)
  float key_az = 0, key_el = 45;
  bool key_moved = false;
  int env = Scene;
  // The environment's rotation and intensity: for the scene's own entries, added to their
  // rotation and multiplying their intensity; for the others, theirs.
  float rotation_deg = 0, intensity = 1;
  bool shadows = true, fur_shadows = true, bounce = true, curved_horizon = true;
  std::filesystem::path bundled, file;  // the bundled HDR image and one given (either may be empty)

  LightPanel(const SceneDesc& d, std::filesystem::path bundled_hdr, std::filesystem::path image)
      : base(d.lights),
        shadows(d.shadows.enabled),
        fur_shadows(d.shadows.fur),
        bounce(d.bounce.enabled),
        curved_horizon(d.btf.curved_horizon),
        bundled(std::move(bundled_hdr)),
        file(std::move(image)) {
    while (key < base.size() && base[key].type == LightType::Environment) ++key;
    if (key < base.size()) {
      const Vec3 l = glm::normalize(base[key].direction);
      key_el = degrees(std::asin(std::clamp(l.y, -1.0f, 1.0f)));
      key_az = degrees(std::atan2(l.x, l.z));
    }
  }
  // Whether a choice can be made (the image choices need an image).
  bool available(int choice) const {
    return choice == Bundled ? !bundled.empty()
           : choice == File  ? !file.empty()
                             : choice >= 0 && choice < kEnvCount;
  }
  void set_key(float az_deg, float el_deg) { key_az = az_deg, key_el = el_deg, key_moved = true; }

  std::vector<LightDesc> lights() const {
    std::vector<LightDesc> out;
    for (size_t i = 0; i < base.size(); ++i) {
      LightDesc l = base[i];
      if (l.type == LightType::Environment) {
        if (env != Scene) continue;
        l.rotation_deg += rotation_deg, l.intensity *= intensity;  // the scene's own, turned and scaled
      } else if (i == key && key_moved) {
        const float a = radians(key_az), e = radians(key_el);
        l.type = LightType::Directional;
        l.direction = Vec3(std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a));
      }
      out.push_back(l);
    }
    if (env == Scene || env == None || !available(env)) return out;
    LightDesc e;
    e.type = LightType::Environment;
    if (env == Constant) {
      e.environment = EnvironmentKind::Constant, e.color = Vec3(0.2f);
    } else if (env == Sky) {
      e.environment = EnvironmentKind::Sky;
      e.zenith = Vec3(0.10f, 0.14f, 0.22f), e.horizon = Vec3(0.20f, 0.20f, 0.22f),
      e.ground = Vec3(0.05f, 0.045f, 0.04f);
    } else {
      e.environment = EnvironmentKind::Image, e.image = env == Bundled ? bundled : file;
    }
    e.rotation_deg = rotation_deg, e.intensity = intensity;
    out.push_back(e);
    return out;
  }
};

}  // namespace pelt::gl
