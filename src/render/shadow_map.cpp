#include <pelt/render/shadow_map.h>

#include <pelt/raster/mesh_raster.h>
#include <pelt/render/surface_pass.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace pelt {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The light's camera over the bounding sphere (centre c, radius r): false for a point light
// inside it.
bool light_camera(const Light& light, const Vec3& c, float r, int size, Camera& cam) {
  cam.width = cam.height = size;
  Vec3 forward;
  float dist;
  if (light.type == LightType::Directional) {
    forward = -light.direction;
    dist = 2.0f * r;
    cam.eye = c - forward * dist;
    cam.projection = Projection::Orthographic;
    cam.ortho_height = 2.0f * r;
  } else {
    dist = glm::length(c - light.position);
    if (dist < 1.05f * r) return false;
    forward = (c - light.position) / dist;
    cam.eye = light.position;
    cam.projection = Projection::Perspective;
    cam.fov_y = 2.0f * std::asin(std::min(1.0f, r / dist)) * 1.02f;
  }
  cam.forward = forward;
  cam.target = c;
  Vec3 t, b;
  orthonormal_basis(forward, t, b);
  cam.right = t;
  cam.up = glm::cross(cam.right, cam.forward);
  cam.near_plane = std::max(dist - 1.01f * r, cam.orthographic() ? 0.0f : 1e-4f * dist);
  cam.far_plane = dist + 1.01f * r;
  cam.view = glm::lookAt(cam.eye, cam.eye + cam.forward, cam.up);
  if (cam.orthographic())
    cam.proj = glm::ortho(-r, r, -r, r, cam.near_plane, cam.far_plane);
  else
    cam.proj = glm::perspective(cam.fov_y, 1.0f, cam.near_plane, cam.far_plane);
  cam.view_proj = cam.proj * cam.view;
  return true;
}

// The depth buffer's [0, 1] value as a distance along forward.
float linear_depth(const Camera& cam, float z) {
  if (!(z < kInf)) return kInf;
  const float n = cam.near_plane, f = cam.far_plane;
  if (cam.orthographic()) return n + z * (f - n);
  const float ndc = 2.0f * z - 1.0f;
  return 2.0f * n * f / ((f + n) - ndc * (f - n));
}

}  // namespace

ShadowMap::ShadowMap(const Light& light, const std::vector<Vec3>& positions,
                     const std::vector<glm::uvec3>& triangles, const Bounds& bounds, int size,
                     const ShadowParams& params)
    : params_(params), type_(light.type), direction_(light.direction), position_(light.position) {
  if (!light_camera(light, bounds.center(), std::max(bounds.radius(), 1e-6f), size, cam_)) return;
  texel_scale_ = cam_.orthographic() ? cam_.ortho_height / float(size)
                                     : 2.0f * std::tan(0.5f * cam_.fov_y) / float(size);
  SurfaceGeometry g;
  g.positions = positions;
  g.triangles = triangles;
  MeshRasterScratch scratch;
  depth_pass(cam_, g, scratch, depth_);
  float* d = depth_.pixel(0, 0);
  const size_t n = size_t(size) * size_t(size);
  for (size_t i = 0; i < n; ++i) d[i] = linear_depth(cam_, d[i]);
  // The nearest and farthest depth of each kBlock x kBlock block of texels.
  blocks_ = (size + kBlock - 1) / kBlock;
  block_range_.assign(size_t(blocks_) * size_t(blocks_), Vec2(kInf, -kInf));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      Vec2& r = block_range_[size_t(y / kBlock) * size_t(blocks_) + size_t(x / kBlock)];
      const float v = d[size_t(y) * size_t(size) + size_t(x)];
      r.x = std::min(r.x, v), r.y = std::max(r.y, v);
    }
}

void ShadowMap::set_fur(std::unique_ptr<FurOpacityMap> fur) {
  static std::atomic<uint64_t> revisions{0};
  fur_ = std::move(fur);
  fur_revision_ = ++revisions;
}

bool ShadowMap::made_for(const Light& light) const {
  if (light.type != type_) return false;
  return light.type == LightType::Directional ? light.direction == direction_ : light.position == position_;
}

ShadowMap::Sample ShadowMap::sample(const Vec3& p, const Vec3& n, const Vec3& l) const {
  if (empty()) return {};
  Sample out;
  out.body = body_visibility(p, n, l);
  if (fur_ && out.body > 0) out.fur = fur_->transmittance(p + n * params_.lift, n, l, params_.lift);
  return out;
}

float ShadowMap::body_visibility(const Vec3& p, const Vec3& n, const Vec3& l) const {
  const float depth_p = glm::dot(p - cam_.eye, cam_.forward);
  const float texel = cam_.orthographic() ? texel_scale_ : texel_scale_ * std::max(depth_p, 0.0f);
  const Vec3 q = p + n * (params_.lift + params_.normal_offset * texel);
  const Vec4 clip = cam_.to_clip(q);
  if (!(clip.w > 0)) return 1.0f;
  const Vec3 s = cam_.clip_to_screen(clip);
  const float depth_q = glm::dot(q - cam_.eye, cam_.forward);
  const float c = std::abs(glm::dot(n, l));
  const float tan_t = c > 0.124f ? std::sqrt(std::max(0.0f, 1.0f - c * c)) / c : 8.0f;
  const float R = params_.filter_texels;
  const float limit = depth_q - texel * params_.bias * (1.0f + R * tan_t);
  const int size = depth_.width();
  const float* d = depth_.pixel(0, 0);
  auto lit = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= size || y >= size) return 1.0f;
    return d[size_t(y) * size_t(size) + size_t(x)] >= limit ? 1.0f : 0.0f;
  };
  if (R <= 0) return lit(int(std::floor(s.x)), int(std::floor(s.y)));
  // Box filter [s - R, s + R]^2 over the texels it overlaps, weighted by the overlap.
  const float x0 = s.x - R, x1 = s.x + R, y0 = s.y - R, y1 = s.y + R;
  const int tx0 = int(std::floor(x0)), tx1 = int(std::ceil(x1)) - 1;
  const int ty0 = int(std::floor(y0)), ty1 = int(std::ceil(y1)) - 1;
  // Inside the map, the blocks under the box first: every test passes where their nearest depth
  // does, none where their farthest fails (most points: the answer, 1 or 0, of the loop below).
  if (tx0 >= 0 && ty0 >= 0 && tx1 < size && ty1 < size) {
    float lo = kInf, hi = -kInf;
    for (int by = ty0 / kBlock; by <= ty1 / kBlock; ++by)
      for (int bx = tx0 / kBlock; bx <= tx1 / kBlock; ++bx) {
        const Vec2 r = block_range_[size_t(by) * size_t(blocks_) + size_t(bx)];
        lo = std::min(lo, r.x), hi = std::max(hi, r.y);
      }
    if (lo >= limit) return 1.0f;
    if (hi < limit) return 0.0f;
  }
  float sum = 0;
  int lit_taps = 0, taps = 0;
  for (int ty = ty0; ty <= ty1; ++ty) {
    const float wy = std::min(float(ty + 1), y1) - std::max(float(ty), y0);
    for (int tx = tx0; tx <= tx1; ++tx) {
      const float wx = std::min(float(tx + 1), x1) - std::max(float(tx), x0);
      const float t = lit(tx, ty);
      sum += wx * wy * t;
      lit_taps += t > 0, ++taps;
    }
  }
  // Exactly 1 or 0 where every test agrees (the weights' sum rounds to either side of 1).
  if (lit_taps == taps) return 1.0f;
  if (lit_taps == 0) return 0.0f;
  return std::clamp(sum / (4.0f * R * R), 0.0f, 1.0f);
}

}  // namespace pelt
