#pragma once
// Scene description: plain structs filled by parse_scene() from a JSON scene file, with every
// default in one place. Nothing here knows how to render; render/ builds runtime objects from a
// SceneDesc. The schema is documented key by key in docs/scene.md.

#include <pelt/core/math.h>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace pelt {

struct MeshDesc {
  std::filesystem::path path;  // OBJ, PLY, OFF or glTF
  // Computed normals are joined across seams (vertices at one position) where the faces meet at
  // less than this angle: MeshOptions::crease_deg (geometry/mesh.h), the same default.
  float crease_deg = 60.0f;
};

enum class SamplingMethod { Random, BlueNoise };
struct SamplingDesc {
  int64_t count = 10230;  // the paper's bunny (§5)
  SamplingMethod method = SamplingMethod::BlueNoise;
  uint64_t seed = 1;
};

enum class TiltMode { Normal, Direction, Toward, Away, Vertex };
struct TiltDesc {
  TiltMode mode = TiltMode::Normal;
  Vec3 direction{0, 0, -1};     // mode direction: a world vector
  std::optional<Vec3> point;    // mode toward/away: a world point (default: the mesh's bounds centre)
  float elevation_deg = 30.0f;  // angle above the tangent plane; 90 = along the normal (§5: 30°)
  float jitter_deg = 0.0f;      // random deviation of the tilt, degrees (see sampling/tilt.h)
  uint64_t seed = 2;
};

enum class Anchor { Center, Base };
struct MicropolygonDesc {
  float size = 0.04f;   // apparent height L as a fraction of the model's length (§5: 0.04)
  float aspect = 0.0f;  // width / height; 0 = the material unit's own aspect
  Anchor anchor = Anchor::Center;
  float switch_deg = 20.0f;  // second creation rule when the tilt is within this angle of the view
  float blend_deg = 5.0f;    // the two rules are blended over this band above switch_deg
  bool cull_backfacing = true;
  bool depth_prepass = true;  // draw the mesh into the depth buffer first
  // The prepass draws the mesh pushed inward by this fraction of L, so a quad centred on its
  // point keeps its lower half (the fur's roots) instead of losing it inside the body.
  float prepass_inset = 0.5f;
};

enum class UnitSelect { Nearest, Blend };
struct UnitDesc {
  std::filesystem::path path;  // a material unit folder (unit.json + images); empty = no pattern pass
  UnitSelect select = UnitSelect::Nearest;
};

struct PatternDesc {
  std::vector<float> thresholds{0.4f, 0.5f, 0.6f};  // §4.4
  bool single_traversal = true;                     // all thresholds in one traversal
  // Gray of the body where no micropolygon covers it (gaps between strands); NaN = half the
  // unit's mean gray; negative = not drawn (transparent).
  float body_gray = std::numeric_limits<float>::quiet_NaN();
};

struct BtfDesc {
  std::filesystem::path path;  // a .pbtf file; empty = no BTF pass (white shading)
  float offset = 0.0f;         // offset surface distance, fraction of the model's length
  float uv_scale = 1.0f;       // texture repeats per unit of mesh uv
  int shading_rate = 8;        // 1: shade every pixel; 2: once per 2x2 block on one smooth piece of surface;
                               // 4 (8): on a 4 (8)-pixel lattice, interpolated over cells on one smooth piece
};

enum class LightType { Directional, Point };
struct LightDesc {
  LightType type = LightType::Directional;
  Vec3 direction{0.3f, 0.6f, 0.75f};  // towards the light (directional)
  Vec3 position{0, 2, 2};             // point lights
  Vec3 color{1, 1, 1};                // radiance scale (linear RGB)
};

enum class Projection { Perspective, Orthographic };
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

enum class CompositeMode { PerPixel, PerImage };
struct ImageDesc {
  int width = 512, height = 512;
  Vec4 background{1, 1, 1, 1};  // linear RGBA; alpha 0 = transparent
};

struct SceneDesc {
  std::filesystem::path file;  // the scene file, for messages
  MeshDesc mesh;
  SamplingDesc sampling;
  TiltDesc tilt;
  MicropolygonDesc micropolygons;
  UnitDesc unit;
  PatternDesc pattern;
  BtfDesc btf;
  std::vector<LightDesc> lights{LightDesc{}};
  CameraDesc camera;
  ImageDesc image;
  CompositeMode composite = CompositeMode::PerPixel;
  float exposure = 1.0f;
};

// Reads and validates a scene file, then applies `overrides` ("key.path=value", from --set).
// Relative paths resolve against the scene file's folder (command-line ones against the working
// folder). Throws InputError naming the file and key path, or UsageError for a malformed --set.
SceneDesc parse_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
// The same from JSON text, with `file` used for messages and `base_dir` for relative paths.
SceneDesc parse_scene_text(const std::string& text, const std::string& file,
                           const std::filesystem::path& base_dir,
                           const std::vector<std::string>& overrides = {});

// The bundled default scene (examples/bunny_fur.json), found beside the executable's install
// prefix or in the source tree. Throws InputError when it cannot be found.
std::filesystem::path default_scene_path();

}  // namespace pelt
