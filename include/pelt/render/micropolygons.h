#pragma once
// Micropolygon creation (paper §4.3). One quad per surface point per frame, built from the
// point's position p, unit normal n and unit tilt t, and the unit vector v from p to the eye.
//
// Reading of the paper taken here (docs/design.md, "Reading the paper"): with α the angle between t and v,
// the part of t the viewer sees has length sin α, so the vertical edge is pv = L · t / sin α and
// its apparent length is exactly L from every view. The paper writes t / |cos φ|; that is the
// same edge when φ is the angle between t and the image plane (φ = 90° − α), which is the only
// reading under which the edge "approaches infinity when φ approaches zero" as the text says.
// The horizontal edge is ph = W · N(t × v), perpendicular to t and v, so its apparent length is W.
//
// When α < switch (the viewer looks nearly along the strands) the second rule applies:
// ph = W · N(n × v), pv = L · N(v × ph): a quad facing the viewer, its vertical edge along the
// apparent normal. When n is also parallel to v, the camera's right vector gives ph. Between
// switch and switch + blend the vertical edges of both rules are interpolated and rescaled so the
// apparent height stays L, and ph is derived from the blended pv (ph = N(pv × v)), which is what
// both rules give at their ends: the quad moves continuously across the switch (no popping).
//
// Texture coordinates: u along ph (0 at the left edge, 1 at the right), v along pv (0 at the
// root end, 1 at the tip end); corner k of Micropolygon::corner has (u, v) = kCornerUv[k].

#include <pelt/core/math.h>
#include <pelt/core/names.h>
#include <pelt/raster/camera.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pelt {

// Where a micropolygon stands on its point: centred on it, or with the strand's root on it.
enum class Anchor { Center, Base };
inline constexpr auto kAnchorNames = name_table<Anchor>({{Anchor::Center, "center"}, {Anchor::Base, "base"}});
// The scene file's "micropolygons" section (docs/scene.md); Scene turns it into
// MicropolygonParams (world-unit sizes, radians).
struct MicropolygonDesc {
  float size = 0.04f;   // apparent height L as a fraction of the model's length (§5: 0.04)
  float aspect = 0.0f;  // width / height; 0 = the material unit's own aspect
  // The strand's root on the point, so each tuft grows out of the body as it does in the world
  // (the paper centres the quad on its point, which puts half of every tuft inside the body and
  // keeps the fur from standing out past the silhouette).
  Anchor anchor = Anchor::Base;
  float switch_deg = 20.0f;  // second creation rule when the tilt is within this angle of the view
  float blend_deg = 5.0f;    // the two rules are blended over this band above switch_deg
  bool cull_backfacing = true;
  // Culling keeps the points up to this angle behind the silhouette (n . v >= -sin(margin)): their
  // strands still reach out past it. A strand of apparent length L rooted at angle b behind the
  // outline of a body of local radius R reaches past it when R b^2 / 2 < L, about 35 degrees for
  // the paper's L = 0.04 model lengths on a body a fifth of the model across; the prepass's
  // depth hides the rest of those quads.
  float cull_margin_deg = 30.0f;
  bool depth_prepass = true;  // draw the mesh into the depth buffer first
  // The prepass draws the mesh pushed inward by this fraction of L. With the centre anchor 0.5
  // keeps the quads' lower halves (the fur's roots) from vanishing inside the body; with the base
  // anchor nothing of a tuft is inside the body and 0 is right (an inset would show the gaps
  // between tufts as holes onto the far side of the body).
  float prepass_inset = 0.0f;
};

inline constexpr Vec2 kCornerUv[4] = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};

// Which material-unit images texture a micropolygon and with which weights (sum 1).
struct ImageChoice {
  uint16_t image[3] = {0, 0, 0};
  float weight[3] = {1, 0, 0};
  uint8_t count = 1;
};

// View-direction selector: which images texture the micropolygon of a point with normal n and
// tilt t seen along v (the view expressed in the point's tilt frame, §4.3). The renderer
// implements it with the material unit's selection (material/view_select.h).
class ViewSelector {
 public:
  virtual ~ViewSelector() = default;
  virtual ImageChoice select(const Vec3& n, const Vec3& t, const Vec3& v) const = 0;
};

struct Micropolygon {
  Vec3 corner[4];  // world space, in kCornerUv order
  Vec3 point;      // the surface point it stands on
  ImageChoice images;
  float lod = 0;             // mip level from the screen footprint
  uint32_t id = 0;           // the surface point's index: breaks depth ties, so drawing is order-free
  bool second_rule = false;  // built (at least partly) by the second rule
};

// Geometry of one micropolygon frame: the vertical and horizontal edge vectors.
struct MicropolygonFrame {
  Vec3 pv, ph;
  float rule1_weight = 1;  // 1 = first rule only, 0 = second rule only
};

// The two edges for one point (pure geometry, no culling). `cam_right` is the stable fallback
// horizontal direction when n and t are both parallel to v.
MicropolygonFrame micropolygon_frame(const Vec3& n, const Vec3& t, const Vec3& v, float L, float W,
                                     float switch_rad, float blend_rad, const Vec3& cam_right);

struct MicropolygonParams {
  float height = 0.05f;  // L, world units
  float width = 0.025f;  // W, world units
  float switch_rad = radians(MicropolygonDesc{}.switch_deg);
  float blend_rad = radians(MicropolygonDesc{}.blend_deg);
  Anchor anchor = Anchor::Base;
  // Per unit view, the texture v of its strand root (the base anchor puts the heaviest chosen
  // view's on the point); a view not listed has its root at v = 0.
  std::vector<float> view_root_v;
  bool cull_backfacing = true;
  float cull_min_cos = -0.5f;               // culling drops points with n . v below this (-sin(cull margin))
  int image_width = 64, image_height = 64;  // for the mip level
  // The unit's strand width in level-0 texels (UnitTexture::strand_width) for the strand rule
  // of micropolygon_lod; 0: the footprint rule (pattern.mip_level = footprint).
  float strand_texels = 0.0f;
  float max_sharpen = 3.0f;  // the strand rule's limit in levels (PatternDesc::mip_sharpen, <= kMaxSharpen)
};

// The strand rule never samples the unit more than 2^kMaxSharpen times finer than the pixel
// footprint: beyond that the alpha test would see under 1/64 of the texels under a pixel, and the
// picture would turn into noise that changes with every small camera move. A scene's
// pattern.mip_sharpen sets a limit at or below it.
inline constexpr float kMaxSharpen = 3.0f;

// The mip level of a micropolygon whose pixel footprint asks for level `footprint_lod` (log2 of
// level-0 texels per pixel, >= 0). The footprint rule (strand_texels <= 0) returns it: the
// texture averaged over the pixel, in which strands narrower than a pixel fade into their
// neighbours and the gray between them flattens. The strand rule keeps a strand's texels apart
// from the gaps beside it: it samples the level at which a strand is one texel wide,
// log2(strand_texels), when that is finer than the footprint's, so a sub-pixel strand is still drawn
// by the alpha test as a line about a pixel wide, with the contrast of the unit's image; never
// more than `max_sharpen` levels finer than the footprint's (a strand a quarter of a pixel wide
// drawn a whole pixel wide has four times its share of the pixel: with the limit at 3 the fur's
// strand contrast was 1.34 times the path tracer's).
inline float micropolygon_lod(float footprint_lod, float strand_texels, float max_sharpen = kMaxSharpen) {
  if (!(strand_texels > 0.0f)) return footprint_lod;
  const float strand_level = strand_texels > 1.0f ? std::log2(strand_texels) : 0.0f;
  return std::min(footprint_lod, std::max(strand_level, footprint_lod - max_sharpen));
}

// Builds the micropolygons of all points for `camera` (parallel; deterministic output order =
// point order, culled points skipped). `scales`, when given, holds a size factor per point: that
// point's quad is params.height x params.width times it (a groom's strand length, a length map).
void build_micropolygons(const Vec3* positions, const Vec3* normals, const Vec3* tilts, size_t count,
                         const Camera& camera, const MicropolygonParams& params, const ViewSelector& selector,
                         std::vector<Micropolygon>& out, const float* scales = nullptr);

}  // namespace pelt
