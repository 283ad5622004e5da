#pragma once
// A procedural strand model and a small offline renderer for it: the source of the synthetic
// material units (`pelt unit synth`) and of the synthetic BTFs (`pelt btf synth`), so both show
// the same material.
//
// Geometry. A strand is a polyline with a radius per point (a tapered fibre) and an albedo; a
// StrandPatch is a set of strands. Lengths are in "strand units": a preset's strands (or its
// towel loop) are about 1 long.
//
// Frames.
//  - make_tuft() builds one material unit — a lock of fur, a carpet tuft, a towel loop — in the
//    unit's tilt frame (material_unit.h) with coordinates x = r (reference axis, the side of the
//    surface normal), y = s, z = t (tilt axis): the root at the origin, the strands growing
//    towards +z. The line from the root to the mean tip position is the z axis exactly.
//  - make_patch() builds a square, tileable piece of the material over the xy plane, for BTFs:
//    z is the surface normal, roots lie at z = 0 in [0, P) x [0, P) (P = `period`), strands grow
//    towards +z, and the tilt direction lies in the xz plane leaning towards +x:
//    t = (cos e, 0, sin e) for the preset's elevation e, the BTF frame of docs/design.md (x = the
//    tilt projected onto the tangent plane). The patch is the one the Cycles acquisition renders
//    (tools/reference/acquire.py, patch_strands; patch_statistics() below): whole make_tuft()
//    tufts on a jittered grid at the preset's density, mapped r -> (−sin e, 0, cos e),
//    s -> (0, −1, 0), t -> (cos e, 0, sin e), turned about z by a per-tuft random angle (within
//    12° for fur, any for carpet and towel) and scaled by 0.92-1.08 (radii too), so that the
//    patch and the unit agree; each strand's albedo is the preset's colour times a uniform
//    1 ± the preset's variation (the acquisition's material). Strands may reach outside the
//    square; the patch is periodic: a strand at p also stands at p + (iP, jP, 0) for all
//    integers i, j.
//
// Cameras are orthographic. A view direction `view` is the unit vector from the strands
// towards the eye, in the patch's (or tuft's) frame.
//  - Framing::Ortho: an image `extent` world units tall centred on `center`; its up axis is
//    `up` made perpendicular to `view`, its right axis = up × view. Periodic copies are not drawn.
//  - Framing::Tile (periodic patches, view.z > 0): the image is the patch rectified onto its base
//    plane, the way measured BTF images are: pixel (i, j) (j from the top row) shows what is seen
//    along −view through the base point x = (i + 0.5) P / W, y = (1 − (j + 0.5) / H) P, z = 0,
//    with the periodic copies drawn, so the image tiles seamlessly. Requires W == H.
//
// Lights are directional: `direction` is the unit vector towards the light in the same frame,
// `color` its linear RGB radiance (a white Lambertian plane facing the light has radiance
// `color`). Shading per fibre with unit tangent T, light L, eye E and half vector H = N(L + E),
// by the fibre model (StrandRenderOptions::fibre):
//  - FibreModel::Lambert (derived in strand_render.cpp, docs/btf.md): a fibre is a
//    cylinder with a Lambertian surface, single-scattering albedo a, whose width-averaged
//    radiance is (1 − F_R) a sin(T, L) ((π − ψ) cos ψ + sin ψ) / 4 (ψ the azimuth between L and E
//    about T), plus the Kajiya–Kay lobe (1 − (T·H)²)^(shininess / 2) normalised to reflect the
//    Fresnel share F_R = 0.075, both times fiber_opacity and the transmittance; a is the strand's
//    albedo. In Tile framing a
//    multiple-scattering term (Chandrasekhar–Hapke by the similarity relation, from the fibre's
//    albedo (1 − F_R) a + F_R and asymmetry — its cylinder's and its R lobe's —, the light's and
//    the eye's elevation and the layer's optical depth towards the light: layer_scattering) is
//    added to every fibre. `specular` is unused.
//  - FibreModel::KajiyaKay (the renderer's default; Kajiya & Kay 1989, single scattering only, not
//    energy-conserving):
//      albedo · diffuse · sin(T, L) + specular · (1 − (T·H)²)^(shininess / 2).
//  - FibreModel::Chiang (the default of btf synth and unit synth since session 12: the closest to
//    a Cycles acquisition, docs/btf.md): Chiang et al. 2016's hair fibre as Cycles' Principled
//    Hair has it (src/strands/chiang_fibre.h): R, TT, TRT and residual lobes averaged over the
//    fibre's width, the strand's albedo read as Principled Hair's "Color" (mapped to an absorption),
//    StrandShading's roughness and IOR; radiance π S̄ per unit light colour. The shadow maps'
//    transmittance is turned into the forward-scattered one, exp(−n (1 − ω g)) per channel after n
//    fibres (ω, g the fibre's albedo and asymmetry), and in Tile framing the multiple scattering of
//    FibreModel::Lambert's term (similarity relation) is added at the Chiang fibre's ω and g
//    (StrandLighting's layer_*; derivation in strand_render.cpp). `fiber_opacity` only converts the
//    map's depth to a number of fibres; diffuse, specular and shininess are unused.
// Each times the light's colour and its transmittance through the other fibres
// (self-shadowing), plus `ambient` · albedo (a for Lambert) · colour unshadowed. Self-shadowing
// uses an opacity shadow map per light
// (Kim & Neumann 2001): the fibres' projected area is deposited into a grid of `shadow_layers`
// depth slices, and a fibre point's transmittance is exp(−the optical depth between it and the
// light); in Tile framing the map is sheared along the light and wraps with the patch.
// Coverage is analytic: each fibre segment covers a pixel by the overlap of its (projected)
// width with the pixel across the fibre; the fragments of a pixel are composited front to back,
// so the alpha of an image is the fraction of the pixel the fibres cover.

#include <pelt/core/image.h>
#include <pelt/core/math.h>

#include <cstdint>
#include <string>
#include <vector>

namespace pelt {

enum class StrandPreset { Fur, Carpet, Towel };

// How a fibre scatters light (see above).
enum class FibreModel { Lambert, KajiyaKay, Chiang };

// "lambert", "kajiya-kay", "chiang".
const char* fibre_model_name(FibreModel model);
// Parses a fibre model name; throws UsageError listing the choices.
FibreModel parse_fibre_model(const std::string& name);

// "fur", "carpet", "towel".
const char* strand_preset_name(StrandPreset preset);
// Parses a preset name; throws UsageError listing the choices.
StrandPreset parse_strand_preset(const std::string& name);

struct Strand {
  std::vector<Vec3> points;   // root first; at least two
  std::vector<float> radius;  // one per point, > 0
  Vec3 albedo{0.5f};          // linear RGB diffuse reflectance
};

// Fibre reflectance shared by a patch's strands (see the shading formulas above).
struct StrandShading {
  float diffuse = 1.0f;
  float specular = 0.25f;
  float shininess = 60.0f;
  // FibreModel::Chiang: the longitudinal and the radial roughness (both this, as the references
  // set Principled Hair's) and the index of refraction.
  float roughness = 0.3f;
  float ior = 1.55f;
};

struct StrandPatch {
  std::vector<Strand> strands;
  StrandShading shading;
  float period = 0.0f;     // > 0: periodic in x and y with this period (make_patch); 0: a lone tuft
  float elevation = 0.0f;  // make_patch: the tilt's elevation above the base plane, radians
  size_t point_count() const;
};

// The statistics of a preset's patch: those of the patch the Cycles acquisition renders
// (tools/reference/acquire.py: ELEVATION, DENSITY, TUFTS_A_SIDE; render_reference.py's hair
// material and VARIATION; grooms.py's BASE_ALBEDO).
struct PatchStatistics {
  float density = 1.0f;        // tufts per strand length: the square root of tufts per unit area
  float elevation = 0.0f;      // the tilt's elevation above the base plane, radians
  int tufts_a_side = 6;        // of one default period (patch_period)
  Vec3 albedo{0.5f};           // the strands' colour (Principled Hair's "Color" in Cycles)
  float albedo_variation = 0;  // a strand's albedo: albedo × uniform in [1 − v, 1 + v]
  Vec3 base_albedo{0.15f};     // the opaque base under the strands: half the strands' colour
};
PatchStatistics patch_statistics(StrandPreset preset);
// The acquisition's period: tufts_a_side / density strand units (fur 2.31, carpet 1.43, towel 2.07).
float patch_period(StrandPreset preset);

// One material unit of `preset` in its tilt frame (see above); deterministic for a seed.
StrandPatch make_tuft(StrandPreset preset, uint64_t seed);
// A tileable square patch of `preset` with period `tile_size` (strand units, > 0) and
// round(tile_size × density)² tufts (patch_statistics; 6 x 6 at patch_period). Deterministic for
// a seed.
StrandPatch make_patch(StrandPreset preset, uint64_t seed, float tile_size);

struct StrandCamera {
  enum class Framing { Ortho, Tile };
  Framing framing = Framing::Ortho;
  Vec3 view{0, 0, 1};  // unit, from the strands towards the eye
  int width = 64, height = 64;
  // Ortho framing only:
  Vec3 center{0, 0, 0.5f};
  Vec3 up{0, 0, 1};     // up hint; must not be parallel to view
  float extent = 1.5f;  // world height of the image
};

struct StrandLight {
  Vec3 direction{0, 0, 1};  // unit, towards the light
  Vec3 color{1, 1, 1};      // linear RGB radiance
};

struct StrandRenderOptions {
  int supersampling = 1;       // s x s subpixels per pixel, averaged (coverage is analytic already)
  bool self_shadowing = true;  // opacity shadow maps; off: every fibre sees every light
  float fiber_opacity = 0.7f;  // share of the light a fibre blocks where it covers the light's path
  int shadow_resolution = 96;  // shadow-map cells across the patch (or the tuft's extent)
  int shadow_layers = 32;      // depth slices of the shadow map (periodic patches: for a light
                               // from overhead; a light at θ gets shadow_layers / cos θ, at most
                               // 16 x, so the slices are equally thick along every light's path)
  float ambient = 0.0f;        // unshadowed share of each light, times albedo
  bool ground = false;         // Tile framing: an opaque Lambertian base plane z = 0 under the fibres
  Vec3 ground_albedo{0.15f};
  FibreModel fibre = FibreModel::KajiyaKay;
};

// The scattering of one fibre under FibreModel::Lambert, per unit light colour (the derivation
// is in strand_render.cpp). T, L, E are unit vectors: the tangent, towards the light, towards
// the eye.
class FibreScattering {
 public:
  explicit FibreScattering(float shininess);  // tabulates the R lobe's normalisation
  // Width-averaged radiance of an unshadowed fibre of single-scattering albedo a (opacity 1):
  // (1 − F_R) a lambert_cylinder + specular.
  float single(const Vec3& T, const Vec3& L, const Vec3& E, float a) const;
  // The R lobe: (1 − (T·H)²)^(shininess / 2), scaled so that it reflects F_R of the light the
  // fibre intercepts, for every angle between T and L.
  float specular(const Vec3& T, const Vec3& L, const Vec3& E) const;
  // The asymmetry (mean cosine of the scattering angle) of the R lobe for a light at the angle
  // θ_L to the tangent, |cos θ_L| = abs_cos_tl (tabulated with the normalisation).
  float specular_asymmetry(float abs_cos_tl) const;
  // A Lambertian cylinder of albedo 1: sin(T, L) ((π − ψ) cos ψ + sin ψ) / 4.
  static float lambert_cylinder(const Vec3& T, const Vec3& L, const Vec3& E);
  // Radiance scattered two or more times out of a layer of isotropically scattering fibres of
  // single-scattering albedo a lit from elevation cosine mu0, seen from mu, that stops the share
  // `layer_opacity` of the light: (a / 4) mu0 / (mu0 + mu) (H(mu0) H(mu) − 1) layer_opacity.
  static float multiple(float a, float mu0, float mu, float layer_opacity);
  // The same for fibres whose scattering has the asymmetry g (the mean cosine of the scattering
  // angle) in a layer of optical depth `layer_depth` along the light, by the similarity relation:
  // the isotropic term at the albedo similar_albedo(a, g) and the depth layer_depth (1 − a g),
  // multiple(a', mu0, mu, 1 − exp(−layer_depth (1 − a g))). g = 0 is multiple(a, mu0, mu,
  // 1 − exp(−layer_depth)).
  static float multiple(float a, float g, float mu0, float mu, float layer_depth);
  // The similarity relation's albedo a (1 − g) / (1 − a g): that of the isotropically scattering
  // medium that diffuses light like one of albedo a and asymmetry g (van de Hulst); a for g = 0,
  // below a for forward scattering (g > 0), above it for backward scattering; within [0, 1].
  static float similar_albedo(float a, float g);
  // The asymmetry of a Lambertian cylinder's scattering (lambert_cylinder) for a light at the
  // angle θ_L to its tangent, sin_tl = sin θ_L: −(π/6) sin θ_L (it scatters backwards).
  static float cylinder_asymmetry(float sin_tl);
  // A fibre of albedo a as a scatterer: its single-scattering albedo (1 − F_R) a + F_R (what
  // single() returns of the light, white furnace), and the asymmetry of its scattering, the
  // diffuse part's g_d and the R lobe's g_r weighted by their shares of that albedo.
  static float fibre_albedo(float a);
  static float fibre_asymmetry(float a, float diffuse_g, float specular_g);
  static constexpr float kFresnel = 0.075f;  // F_R: a dielectric fibre of IOR 1.55, width-averaged

 private:
  float shininess_;
  std::vector<float> norm_;
  std::vector<float> asym_;
};

// Linear RGB and alpha (coverage), 4 channels, straight (not premultiplied) alpha. With a ground
// plane alpha is 1 everywhere.
struct StrandImage {
  Image rgba;
};

// Per-light self-shadowing of a patch, computed once and reusable for any camera: the
// transmittance of every strand point towards every light, and (for periodic patches) of the
// base plane. Layout: point_transmittance[point * lights + light], points numbered strand after
// strand; ground_transmittance[(cy * res + cx) * lights + light] over the periodic grid.
struct StrandLighting {
  std::vector<StrandLight> lights;
  std::vector<float> point_transmittance;
  std::vector<float> ground_transmittance;
  int ground_resolution = 0;
  float period = 0.0f;
  // FibreModel::Chiang only, per light: the fibres as a layer of scatterers towards it (their
  // albedo ω and forward share ω g per channel, each the mean over the fibres weighted by the light
  // they intercept, and the number of fibres the light crosses down to the base, were they spread
  // evenly over the period; 0 for a lone tuft). Empty for the other models.
  std::vector<Vec3> layer_albedo, layer_forward;
  std::vector<float> layer_crossings;
};

// Shadowing of `patch` for `lights` (all 1 when options.self_shadowing is off). Lights below the
// base plane (direction.z <= 0) of a periodic patch reach nothing.
StrandLighting light_strands(const StrandPatch& patch, const std::vector<StrandLight>& lights,
                             const StrandRenderOptions& options = {});

// A periodic patch's fibres read as a layer of scattering medium over the base, towards a light
// from `direction` (unit, towards the light): the optical depth of the fibres spread evenly over
// the period, down to the base (their projected area along the light times `fiber_opacity` over
// the period's area across the beam), and the asymmetries of the fibres' Lambertian-cylinder
// scattering (−(π/6) times the mean sin θ_L) and of their R lobe (`fibre`'s), each averaged over
// the light the fibres intercept. Zero for a lone tuft (period 0) and a light at or below the
// horizon. FibreModel::Lambert's multiple-scattering term takes them.
struct LayerScattering {
  float depth = 0.0f;
  float diffuse_asymmetry = 0.0f;   // the cylinders' (FibreScattering::cylinder_asymmetry)
  float specular_asymmetry = 0.0f;  // the R lobe's (FibreScattering::specular_asymmetry)
};
LayerScattering layer_scattering(const StrandPatch& patch, const Vec3& direction, float fiber_opacity,
                                 const FibreScattering& fibre);

// The patch seen by `camera`, lit by all `lights` together.
StrandImage render_strands(const StrandPatch& patch, const StrandCamera& camera,
                           const std::vector<StrandLight>& lights, const StrandRenderOptions& options = {});
// One image per light, sharing the rasterisation, coverage and compositing across lights (the
// cost of a further light is a shading pass). Image k is lit by lights[k] alone.
std::vector<StrandImage> render_strands_multi(const StrandPatch& patch, const StrandCamera& camera,
                                              const std::vector<StrandLight>& lights,
                                              const StrandRenderOptions& options = {});
// The same with the shadowing computed beforehand by light_strands() (for many cameras).
std::vector<StrandImage> render_strands_multi(const StrandPatch& patch, const StrandCamera& camera,
                                              const StrandLighting& lighting,
                                              const StrandRenderOptions& options = {});

}  // namespace pelt
