#pragma once
// The render tests' light: directional, of colour 1, toward `toward` (normalised), no shadow map.

#include <pelt/render/lights.h>

namespace pelt::testing {

inline Light directional(const Vec3& toward) {
  Light l;
  l.type = LightType::Directional;
  l.direction = glm::normalize(toward);
  return l;
}

}  // namespace pelt::testing
