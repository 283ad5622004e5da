#pragma once
// Shadows of the body on itself: one depth map per directional or point light, rendered from
// the light with the project's mesh rasterizer (raster/mesh_raster.h) and looked up with a
// box-filtered percentage-closer test. The fur's own shadowing at the scale of a unit stays in
// the BTF and the unit; the map adds the body's large-scale shadow (a leg on the belly, the
// head on the neck). A map depends on the light and the mesh only, never on the camera: the
// Scene builds it once and keeps it (docs/design.md, "Shadows").
//
// Projection: a directional light looks at the mesh's bounding sphere with an orthographic
// camera along −direction; a point light with one perspective camera from its position toward
// the sphere's centre, its field of view just holding the sphere. A point light inside the
// sphere (closer than 1.05 radii to the centre) gets no map and casts no shadow.
//
// Depth is stored as the distance along the light camera's forward axis (world units), so the
// biases below are lengths for both projections.
//
// Lookup at a point p with geometric normal n, light direction l:
//   texel  = the world size of one map texel at p,
//   q      = p + n · (lift + normal_offset · texel)     (the fur's lift, the normal offset),
//   bias   = texel · (slope_bias · (1 + filter_texels · tan θ)), θ = angle(n, l), tan θ ≤ 8,
//   lit    = box filter of width 2 · filter_texels texels centred on q's map position over the
//            per-texel tests depth(q) ≤ stored + bias, each texel weighted by its overlap with
//            the box (filter_texels 0: the single texel under q, a hard edge).
// Texels outside the map, or where the map saw nothing, are lit.
//
// With fur, the map also carries the fur's deep opacity map (render/fur_shadow.h, set by the
// Scene from the micropolygons): sample() returns both factors, the body's test and the fur's
// transmittance at q less the normal offset (the lifted skin point).

#include <pelt/core/image.h>
#include <pelt/geometry/mesh.h>
#include <pelt/raster/camera.h>
#include <pelt/render/fur_shadow.h>
#include <pelt/render/lights.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace pelt {

// The scene file's "shadows" section (docs/scene.md).
struct ShadowDesc {
  bool enabled = true;         // false: no maps at all (the picture before shadows, bit for bit)
  bool fur = true;             // the fur's deep opacity map too (render/fur_shadow.h), where a unit grows
  int map_size = 2048;         // texels on a side, per light
  float filter_texels = 1.5f;  // half-width of the box filter, texels
  float bias = 1.0f;           // slope-scaled depth bias, texels
  float normal_offset = 1.5f;  // receiver pushed along its normal, texels
  // With fur (a unit), the receiver is the fur layer, not the skin: the lookup point is raised
  // this fraction of the micropolygon height along the normal, to the middle of the strands.
  float fur_lift = 0.5f;
};

// What a lookup reads, in the units of the map (derived from a ShadowDesc).
struct ShadowParams {
  float filter_texels = 1.5f, bias = 1.0f, normal_offset = 1.5f;
  float lift = 0.0f;  // world units along the normal, before the normal offset (ShadowDesc::fur_lift)
};

class ShadowMap {
 public:
  // Renders the map of `light` (directional or point) over the mesh. Returns an empty map
  // (empty() true, every lookup lit) for a point light inside the mesh's bounding sphere.
  ShadowMap(const Light& light, const std::vector<Vec3>& positions, const std::vector<glm::uvec3>& triangles,
            const Bounds& bounds, int size, const ShadowParams& params);

  bool empty() const { return depth_.empty(); }
  // What reaches p (geometric normal n, unit direction toward the light l): the body's test and
  // the fur's transmittance, each in [0, 1]. The shaders refine their shading rate at the body's
  // edges only (the fur's factor is smooth over several pixels, shadow_state_bits).
  struct Sample {
    float body = 1.0f, fur = 1.0f;
    float value() const { return body * fur; }
  };
  Sample sample(const Vec3& p, const Vec3& n, const Vec3& l) const;
  // Their product.
  float visibility(const Vec3& p, const Vec3& n, const Vec3& l) const { return sample(p, n, l).value(); }

  // For the GL backend and tests: the light's camera, the depths (size x size, row 0 at the top,
  // +inf where empty) and the lookup's constants.
  const Camera& camera() const { return cam_; }
  const Image& depth() const { return depth_; }
  const ShadowParams& params() const { return params_; }
  // The fur's lift follows the micropolygon size; the map itself does not depend on it.
  void set_lift(float lift) { params_.lift = lift; }
  // World size of a texel per unit of distance along forward (perspective), or absolute (orthographic).
  float texel_scale() const { return texel_scale_; }
  // The light the map was rendered for (a map is reused while these stay the same).
  bool made_for(const Light& light) const;

  // The fur's deep opacity map over this map's camera (null: none), and a number that changes
  // with every change of it, unique across maps (the GL backend uploads it again when it moves).
  void set_fur(std::unique_ptr<FurOpacityMap> fur);
  const FurOpacityMap* fur() const { return fur_.get(); }
  uint64_t fur_revision() const { return fur_revision_; }

 private:
  float body_visibility(const Vec3& p, const Vec3& n, const Vec3& l) const;

  static constexpr int kBlock = 4;
  Camera cam_;
  Image depth_;
  // Per kBlock x kBlock block of texels, their nearest and farthest depth (a quick answer for a
  // box that is all lit or all in shadow).
  std::vector<Vec2> block_range_;
  int blocks_ = 0;
  ShadowParams params_;
  float texel_scale_ = 0;
  LightType type_ = LightType::Directional;
  Vec3 direction_{0}, position_{0};
  std::unique_ptr<FurOpacityMap> fur_;
  uint64_t fur_revision_ = 0;
};

}  // namespace pelt
