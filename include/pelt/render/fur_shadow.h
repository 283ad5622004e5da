#pragma once
// Shadows of the fur on the fur at scales larger than a unit (a tail over a flank, an ear over
// the head, the fringe of a limb past its skin's shadow): a deep opacity map (Yuksel & Keyser
// 2008) per shadowing light, made from the micropolygons as that light sees them and read as
// Beer–Lambert attenuation. The body's shadow stays in the depth map (render/shadow_map.h), the
// fur's shadowing at its own scale in the BTF and the unit; this map adds what neither holds:
// light stopped by fur that does not lie on the receiver's own patch of skin.
//
// What occludes. Every surface point is one strand of the micropolygon height L (times the
// point's scale), from its root along its tilt (the base anchor; centred on the point with the
// centre anchor). Seen from the light, its micropolygon covers W × L of the picture plane (the
// paper's rule keeps its apparent size constant), of which the unit image chosen for the light
// direction covers the fraction c: the mean over the alpha thresholds of the share of texels the
// alpha test keeps. So the strand stops the light over the area a = c · W · L, spread here over
// kSamples points along the strand (their depths from the strand's own world positions). For
// opaque pieces of total area Σa scattered at random over a texel of area A, the light passing is
// exp(−Σa / A): the optical depth τ of a texel is Σa / A, no constant fitted.
//
// The map. Texels are about L / kTexelsPerHeight wide (over the light camera of the body's map):
// the scale the map is for. A texel holds the depth z0 of the first fur it sees and, for each of
// Yuksel & Keyser's three layers past it, [z0, z0 + kLayerEnd[0] · L), then up to kLayerEnd[1] and
// kLayerEnd[2] fur heights, the optical depth a_k of the fur in it and that fur's mean depth m_k.
// Fur beyond the last layer is left out: it is behind the body or more than eight fur heights past
// the first fur, where the body's map and the BTF already hold its shade. Yuksel & Keyser
// interpolate linearly through a layer, which puts a share of the fur at a layer's far end in
// front of a receiver at its near end: with the mean, a layer's fur is spread over m_k ± h_k, h_k
// the distance from m_k to the nearer end of the layer (the whole layer when its fur is even
// through it: their interpolation; never under kMinHalfWidth · L). So a receiver just in front of
// its own fur, deep in the third layer behind an ear, is shadowed by the ear alone.
// The samples are splatted bilinearly; then a_k and a_k · m_k are smoothed by [1 2 1]² (and a
// texel that saw no fur takes the nearest z0 of its 3 × 3 neighbours), so a single strand's
// footprint is a few texels, not a speckle.
//
// The lookup at a receiver point q (the skin lifted to the middle of the fur, ShadowParams::lift):
// τ is the bilinear mix of the four nearest texels' τ(d) (the layers' amounts, each ramping up
// over m_k ± h_k past z0), at the depth d of q less the path through the receiver's own fur
// layer, (L − lift) / max(|n · l|, kMinCos): the BTF holds that layer's shade, measured on a flat
// patch of the same fur, so only fur farther toward the light counts. Less a slope-scaled margin
// too, kSlopeTexels · texel · tan θ (θ the angle between n and l, cos θ >= kMinCos): the depth
// of a tilted surface's layer changes across the texels the lookup mixes, and without it a dense
// pile lit at a slant would shadow itself. Near the terminator the two exclude about ten fur
// heights, more than the layers hold: a curved body's own layer is crossed there on a long path
// the flat formula cannot bound, and a receiver lit that low is dim in the BTF already.
// Transmittance exp(−τ).

#include <pelt/core/math.h>
#include <pelt/material/material_unit.h>
#include <pelt/raster/camera.h>
#include <pelt/render/lights.h>
#include <pelt/render/micropolygons.h>
#include <pelt/sampling/surface_points.h>

#include <vector>

namespace pelt {

// One strand as an occluder: root and tip in world space, and the area a it covers (c · W · L).
struct FurStrand {
  Vec3 root{0}, tip{0};
  float area = 0;
};

class FurOpacityMap {
 public:
  static constexpr float kTexelsPerHeight = 4.0f;
  static constexpr float kLayerEnd[3] = {1.0f, 3.0f, 8.0f};  // in fur heights L past z0
  static constexpr int kSamples = 4;                         // splats along each strand
  static constexpr int kMinSize = 16, kMaxSize = 1024;
  static constexpr float kSlopeTexels = 2.0f;    // the lookup's slope-scaled margin, texels
  static constexpr float kMinCos = 0.1f;         // |n . l| below this counts as this
  static constexpr float kMinHalfWidth = 0.05f;  // h_k at least this many fur heights

  // The map over `light_cam` (a ShadowMap's camera: its width and height are replaced by the
  // map's size) for fur `height` L tall. The size follows from L: kTexelsPerHeight texels per L
  // at the light camera's target, within [kMinSize, kMaxSize].
  FurOpacityMap(const Camera& light_cam, float height, const std::vector<FurStrand>& strands);

  int size() const { return size_; }
  float height() const { return height_; }
  // The light camera at the map's size.
  const Camera& camera() const { return cam_; }
  // World size of a texel per unit of depth along forward (perspective), or absolute (orthographic).
  float texel_scale() const { return texel_scale_; }
  // Two entries per texel (row 0 at the top): (z0 (+inf where no fur), a1, a2, a3), (m1, m2, m3, 0).
  const std::vector<Vec4>& texels() const { return texels_; }

  // τ in front of depth d (along the light camera's forward) at map position s (texels, the
  // map's screen coordinates).
  float optical_depth(const Vec2& s, float d) const;
  // The fraction of the light passing the fur to a receiver at q (the lifted skin point), its
  // normal n, the direction l toward the light and the lift (world units) q stands above the skin.
  float transmittance(const Vec3& q, const Vec3& n, const Vec3& l, float lift) const;

 private:
  Camera cam_;
  int size_ = 0;
  float height_ = 0, texel_scale_ = 0;
  std::vector<Vec4> texels_;
};

// Per view of `unit`, the share c of its texels the alpha test keeps (alpha >= threshold),
// averaged over `thresholds`: the coverage of a micropolygon drawn with that image.
std::vector<float> unit_view_coverage(const MaterialUnit& unit, const std::vector<float>& thresholds);

// The strands of `points` as occluders of `light`: each point's micropolygon (params: L, W, the
// anchor; its scale, if any) with the coverage of the images `selector` picks for the direction
// toward the light.
std::vector<FurStrand> fur_strands(const SurfacePoints& points, const MicropolygonParams& params,
                                   const ViewSelector& selector, const std::vector<float>& coverage,
                                   const Light& light);

// The map size for fur `height` over a light camera whose picture is `extent` world units across
// at its centre distance.
int fur_map_size(float extent, float height);

}  // namespace pelt
