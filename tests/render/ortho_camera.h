#pragma once
// The render tests' camera: orthographic, looking from (0, 0, eye_z) down at the origin, `height`
// world units tall over n x n pixels, framing the bounds [-1, 1]^3.

#include <pelt/raster/camera.h>

namespace pelt::testing {

inline Camera ortho_camera(float eye_z, float height, int n) {
  CameraDesc d;
  d.projection = Projection::Orthographic;
  d.eye = Vec3(0, 0, eye_z), d.target = Vec3(0);
  d.ortho_height = height;
  Bounds b;
  b.extend(Vec3(-1)), b.extend(Vec3(1));
  return make_camera(d, b, n, n);
}

}  // namespace pelt::testing
