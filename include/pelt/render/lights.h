#pragma once
// Lights as the shaders see them: directional (a direction toward the light) and point lights
// (a position, radiance falling off with the squared distance), several at once. Environment
// entries (light arriving from every direction) are not Lights: render/environment.h gathers them.

#include <pelt/core/math.h>
#include <pelt/core/names.h>

#include <filesystem>
#include <vector>

namespace pelt {

class ShadowMap;  // render/shadow_map.h

enum class LightType { Directional, Point, Environment };
inline constexpr auto kLightTypeNames = name_table<LightType>({{LightType::Directional, "directional"},
                                                               {LightType::Point, "point"},
                                                               {LightType::Environment, "environment"}});
// What an environment entry describes (docs/scene.md): one colour from everywhere, a sky blended
// by elevation above the scene's up, or an equirectangular image.
enum class EnvironmentKind { Constant, Sky, Image };
// One entry of the scene file's "lights" array (docs/scene.md).
struct LightDesc {
  LightType type = LightType::Directional;
  Vec3 direction{0.3f, 0.6f, 0.75f};  // towards the light (directional)
  Vec3 position{0, 2, 2};             // point lights
  Vec3 color{1, 1, 1};                // radiance scale (linear RGB); constant environments too
  // Environment entries only.
  EnvironmentKind environment = EnvironmentKind::Constant;
  Vec3 zenith{1, 1, 1}, horizon{1, 1, 1}, ground{1, 1, 1};  // sky: ground defaults to the horizon
  std::filesystem::path image;                              // equirectangular .hdr or .exr
  float rotation_deg = 0;                                   // about up, counter-clockwise from above
  float intensity = 1;                                      // scales the whole entry
  // Directional and point lights: carried with the camera along an animation's camera path
  // (scene/animation.h); as given for the still camera.
  bool follow_camera = false;
  bool shadow = true;  // directional and point: the body casts shadows (scene "shadows" section)
};

struct Light {
  LightType type = LightType::Directional;
  Vec3 direction{0, 0, 1};  // toward the light, unit (directional)
  Vec3 position{0};         // point
  Vec3 color{1};
  // The light's shadow map (borrowed from the Scene that made it; null: no shadow).
  const ShadowMap* shadow = nullptr;

  // Unit direction from p toward the light and the radiance arriving at p.
  void at(const Vec3& p, Vec3& l, Vec3& radiance) const {
    if (type == LightType::Directional) {
      l = direction, radiance = color;
      return;
    }
    const Vec3 d = position - p;
    const float d2 = std::max(glm::dot(d, d), 1e-12f);
    l = d / std::sqrt(d2), radiance = color / d2;
  }
};

// The directional and point lights of `descs` (environment entries are skipped).
std::vector<Light> make_lights(const std::vector<LightDesc>& descs);

}  // namespace pelt
