#pragma once
// Environment light: radiance arriving from every direction, from the scene's `lights` entries of
// type "environment" (docs/scene.md), all of them summed into one Environment.
//
// Directions relative to the scene's up U (camera.up): the forward axis F is world +z projected
// onto the plane across U (world −y when U is ±z), R = U × F (for the default up +y: F = +z,
// R = +x). An equirectangular image maps a direction d to
//     u = 0.5 + atan2(d·R, −d·F) / 2π,   v = acos(d·U) / π
// (u from the left edge, v from the top row), so the image's centre looks along −F — the
// background seen from the default camera, which sits on +F — and +R is to the right of it.
// `rotation_deg` turns an entry about U counter-clockwise seen from above (F toward R, the way
// camera.azimuth_deg turns). A sky is horizon + (zenith − horizon)·(d·U) above the horizon and
// the ground colour below it (the horizon colour unless given).
//
// The shaders never integrate the environment themselves: they read irradiance(), the
// cosine-weighted mean radiance around a direction,
//     E(n) = ∫ L(ω) max(0, n·ω) dω / ∫ max(0, n·ω) dω     (= L for a constant environment),
// from a small prefiltered equirectangular map (kMapWidth x kMapHeight, bilinear, built once from
// a kSourceWidth x kSourceHeight raster of the radiance: images are area-averaged into it). The
// quadrature is normalised by its own kernel sum, so a constant environment comes back exactly.
// A Lambert surface of albedo ρ then reflects ρ·E(n); the BTF shader weights E at the BTF's
// response-weighted mean light direction by the BTF's response (btf/env_response.h).

#include <pelt/core/image.h>
#include <pelt/core/math.h>
#include <pelt/render/lights.h>

#include <vector>

namespace pelt {

class Environment {
 public:
  static constexpr int kSourceWidth = 64, kSourceHeight = 32;
  static constexpr int kMapWidth = 32, kMapHeight = 16;

  // `entries` are the environment entries (type Environment); `images[i]` is entry i's image
  // (read by the caller; ignored for constant and sky entries); `up` the scene's up (unit).
  Environment(const std::vector<LightDesc>& entries, const std::vector<const Image*>& images, const Vec3& up);

  // The radiance arriving from direction `d` (unit, toward where the light comes from).
  Vec3 radiance(const Vec3& d) const;
  // The cosine-weighted mean radiance around `n` (any non-zero vector), from the prefiltered map.
  Vec3 irradiance(const Vec3& n) const;

  // The frame and the map, as the GL backend uploads them: RGB, row-major, row 0 at the zenith;
  // texel (x, y) is the direction at u = (x + 0.5) / W, v = y / (H − 1): the first and last rows
  // lie on the poles, so straight up and straight down are exact.
  const Vec3& up() const { return up_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& right() const { return right_; }
  const std::vector<float>& map() const { return map_; }
  // (u, v) of a direction (any non-zero vector) in the frame above, u in [0, 1), v in [0, 1].
  Vec2 map_coords(const Vec3& d) const;
  // The unit direction at (u, v).
  Vec3 direction_at(Vec2 uv) const;

 private:
  struct Entry {
    LightDesc desc;
    const Image* image = nullptr;
  };
  Vec3 entry_radiance(const Entry& e, const Vec3& d) const;

  std::vector<Entry> entries_;
  Vec3 up_, forward_, right_;
  std::vector<float> map_;
};

}  // namespace pelt
