#pragma once
// Scene description: what parse_scene() reads from a JSON scene file, gathered. Each section's
// type (and its defaults, written once) lives in the module that uses it: SamplingDesc and
// TiltDesc in sampling/, CameraDesc in raster/, UnitDesc in material/, MicropolygonDesc,
// PatternDesc, BtfDesc, LightDesc, ShadowDesc and BounceDesc in render/; the enums' names, which the parser
// and the command line share, are tables beside the enums (core/names.h). Nothing here knows how to render:
// scene/scene.h builds a Scene from a SceneDesc. The schema is documented key by key in docs/scene.md.

#include <pelt/core/math.h>
#include <pelt/geometry/mesh.h>
#include <pelt/material/view_select.h>
#include <pelt/raster/camera.h>
#include <pelt/render/bounce.h>
#include <pelt/render/btf_shader.h>
#include <pelt/render/composite.h>
#include <pelt/render/lights.h>
#include <pelt/render/micropolygons.h>
#include <pelt/render/pattern_pass.h>
#include <pelt/render/shadow_map.h>
#include <pelt/sampling/surface_points.h>
#include <pelt/sampling/tilt.h>
#include <pelt/scene/animation.h>
#include <pelt/scene/object_desc.h>

#include <filesystem>
#include <string>
#include <vector>

namespace pelt {

// The scene file's "image" section.
struct ImageDesc {
  int width = 512, height = 512;
  Vec4 background{1, 1, 1, 1};  // linear RGBA; alpha 0 = transparent
};

struct SceneDesc {
  std::filesystem::path file;  // the scene file, for messages
  MeshDesc mesh;               // objects[0]'s mesh (the first object's, for messages)
  // The objects (scene/object_desc.h): the `objects` array, or one object from the top-level
  // `mesh`, `transform`, `maps` and `groom`. Never empty after parsing.
  std::vector<ObjectDesc> objects;
  SamplingDesc sampling;
  TiltDesc tilt;
  MicropolygonDesc micropolygons;
  UnitDesc unit;
  PatternDesc pattern;
  BtfDesc btf;
  std::vector<LightDesc> lights{LightDesc{}};
  ShadowDesc shadows;
  BounceDesc bounce;
  CameraDesc camera;
  ImageDesc image;
  CompositeMode composite = CompositeMode::PerPixel;
  float exposure = 1.0f;
  AnimationDesc animation;  // the camera path of `pelt render --frames` (scene/animation.h)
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
// The bundled environment image (data/environments/sky_glow.hdr), found the same way; empty when
// it cannot be found.
std::filesystem::path bundled_environment_path();

}  // namespace pelt
