#pragma once
// Cameras: perspective (look-at, vertical field of view) and orthographic. Screen space is in
// pixels with the origin at the top-left corner of the image, x right, y down; pixel (i, j) has
// its centre at (i + 0.5, j + 0.5). Depth is NDC z mapped to [0, 1] (0 = near plane).

#include <pelt/core/math.h>
#include <pelt/core/names.h>
#include <pelt/geometry/mesh.h>

#include <optional>

namespace pelt {

// The scene file's "camera" section (docs/scene.md).
enum class Projection { Perspective, Orthographic };
inline constexpr auto kProjectionNames = name_table<Projection>(
    {{Projection::Perspective, "perspective"}, {Projection::Orthographic, "orthographic"}});
struct CameraDesc {
  Projection projection = Projection::Perspective;
  std::optional<Vec3> eye;     // default: from azimuth/elevation/distance around the target
  std::optional<Vec3> target;  // default: the mesh's bounds centre
  Vec3 up{0, 1, 0};
  float fov_deg = 30.0f;        // vertical field of view (perspective)
  float ortho_height = 0.0f;    // visible height (orthographic); 0 = fit the mesh
  float azimuth_deg = 0.0f;     // eye direction around `up`, from +z towards +x
  float elevation_deg = 10.0f;  // eye elevation above the horizontal plane
  float distance = 0.0f;        // eye distance from target; 0 = fit the mesh
};

struct Camera {
  int width = 0, height = 0;
  Projection projection = Projection::Perspective;
  Vec3 eye{0, 0, 1}, target{0};
  Vec3 forward{0, 0, -1}, right{1, 0, 0}, up{0, 1, 0};  // orthonormal, right-handed
  float fov_y = radians(30.0f);                         // perspective
  float ortho_height = 2.0f;                            // orthographic: visible height in world units
  float near_plane = 0.01f, far_plane = 100.0f;
  Mat4 view{1.0f}, proj{1.0f}, view_proj{1.0f};

  bool orthographic() const { return projection == Projection::Orthographic; }
  Vec4 to_clip(const Vec3& p) const { return view_proj * Vec4(p, 1.0f); }
  // Unit vector from p towards the viewer (the paper's v, §4.3).
  Vec3 view_vector(const Vec3& p) const {
    return orthographic() ? -forward : normalize_or(eye - p, -forward);
  }
  // Screen position (pixels) and depth in [0, 1] of a clip-space point with w > 0.
  Vec3 clip_to_screen(const Vec4& c) const {
    const float iw = 1.0f / c.w;
    return Vec3((c.x * iw * 0.5f + 0.5f) * float(width), (0.5f - c.y * iw * 0.5f) * float(height),
                c.z * iw * 0.5f + 0.5f);
  }
  // World-space size of one pixel at distance `depth_along_forward` from the eye.
  float pixel_size_at(float depth_along_forward) const;
  // pixel_size_at() for many depths, the camera's factor (a tan) computed once: the same values.
  struct PixelSize {
    bool orthographic;
    float ortho_size, tan_half;
    int height;
    float at(float depth_along_forward) const {
      return orthographic ? ortho_size : 2.0f * depth_along_forward * tan_half / float(height);
    }
  };
  PixelSize pixel_size() const;
};

// Builds a camera from its description. Unset eye/target/distance/ortho_height are fitted to
// `bounds` (grown by `margin`, a fraction of the bounds' length, so fur standing off the surface
// stays in the picture).
Camera make_camera(const CameraDesc& desc, const Bounds& bounds, int width, int height, float margin = 0.1f);

// The same camera moved to another azimuth around its target (for orbits and benchmarks).
Camera orbit_camera(const CameraDesc& desc, const Bounds& bounds, int width, int height, float azimuth_deg,
                    float margin = 0.1f);

}  // namespace pelt
