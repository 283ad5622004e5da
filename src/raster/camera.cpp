#include <pelt/raster/camera.h>

#include <pelt/core/error.h>

#include <algorithm>

namespace pelt {

Camera::PixelSize Camera::pixel_size() const {
  return {orthographic(), ortho_height / float(height), std::tan(0.5f * fov_y), height};
}

float Camera::pixel_size_at(float d) const {
  return pixel_size().at(d);
}

Camera make_camera(const CameraDesc& desc, const Bounds& bounds, int width, int height, float margin) {
  PELT_CHECK(width > 0 && height > 0);
  Camera c;
  c.width = width, c.height = height;
  c.projection = desc.projection;
  c.fov_y = radians(desc.fov_deg);
  const float aspect = float(width) / float(height);
  const float radius = bounds.radius() + margin * bounds.length();
  c.target = desc.target.value_or(bounds.center());
  const Vec3 up_hint = desc.up;
  if (desc.eye) {
    c.eye = *desc.eye;
  } else {
    // Eye direction from azimuth (around up, from +z towards +x) and elevation.
    Vec3 ref_fwd = std::abs(up_hint.z) < 0.9f ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
    ref_fwd = glm::normalize(ref_fwd - glm::dot(ref_fwd, up_hint) * up_hint);
    const Vec3 ref_right = glm::cross(up_hint, ref_fwd);
    const float az = radians(desc.azimuth_deg), el = radians(desc.elevation_deg);
    const Vec3 dir =
        std::cos(el) * (std::cos(az) * ref_fwd + std::sin(az) * ref_right) + std::sin(el) * up_hint;
    float dist = desc.distance;
    if (dist <= 0) {
      // Fit the bounding sphere in the narrower of the two fields of view.
      const float half = 0.5f * c.fov_y;
      const float half_narrow = aspect >= 1 ? half : std::atan(std::tan(half) * aspect);
      dist = c.orthographic() ? radius * 4.0f : radius / std::sin(half_narrow);
    }
    c.eye = c.target + dir * dist;
  }
  c.forward = normalize_or(c.target - c.eye, Vec3(0, 0, -1));
  Vec3 r = glm::cross(c.forward, up_hint);
  if (glm::length(r) < 1e-6f) {
    Vec3 t, b;
    orthonormal_basis(c.forward, t, b);
    r = t;
  }
  c.right = glm::normalize(r);
  c.up = glm::cross(c.right, c.forward);
  c.ortho_height = desc.ortho_height > 0 ? desc.ortho_height : 2.0f * radius / std::min(1.0f, aspect);
  // Near and far planes around what can be seen of the bounds.
  const float dist_to_target = glm::dot(c.target - c.eye, c.forward);
  const float dist_to_center = glm::dot(bounds.center() - c.eye, c.forward);
  c.far_plane = std::max(dist_to_center, dist_to_target) + 2.0f * radius;
  c.near_plane = std::max(c.far_plane * 1e-4f, std::min(dist_to_center, dist_to_target) - 2.0f * radius);
  if (c.orthographic())
    c.near_plane = std::min(dist_to_center, dist_to_target) - 2.0f * radius;  // may be < 0
  c.view = glm::lookAt(c.eye, c.eye + c.forward, c.up);
  if (c.orthographic()) {
    const float hh = 0.5f * c.ortho_height, hw = hh * aspect;
    c.proj = glm::ortho(-hw, hw, -hh, hh, c.near_plane, c.far_plane);
  } else {
    c.proj = glm::perspective(c.fov_y, aspect, c.near_plane, c.far_plane);
  }
  c.view_proj = c.proj * c.view;
  return c;
}

Camera orbit_camera(const CameraDesc& desc, const Bounds& bounds, int width, int height, float azimuth_deg,
                    float margin) {
  CameraDesc d = desc;
  if (d.eye) {
    // Rotate the given eye around the up axis through the target.
    const Vec3 target = d.target.value_or(bounds.center());
    const Mat4 rot = glm::rotate(Mat4(1.0f), radians(azimuth_deg - desc.azimuth_deg), d.up);
    d.eye = target + Vec3(rot * Vec4(*d.eye - target, 0.0f));
  } else {
    d.azimuth_deg = azimuth_deg;
  }
  return make_camera(d, bounds, width, height, margin);
}

}  // namespace pelt
