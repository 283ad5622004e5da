#pragma once
// The scene's objects loaded (scene/object_desc.h): every object's mesh transformed to world
// space and concatenated into one mesh (objects without a groom first, so that the sampled
// triangles are a prefix), the maps read, the grooms' strands transformed; and the points made
// from them: samples on the sampled prefix (area-uniform over the transformed meshes, so each
// object gets points by its world area), shaped by its maps, then every groom's strand roots.

#include <pelt/core/image.h>
#include <pelt/core/progress.h>
#include <pelt/geometry/mesh.h>
#include <pelt/sampling/surface_points.h>
#include <pelt/sampling/tilt.h>
#include <pelt/scene/scene_desc.h>

#include <optional>
#include <string>
#include <vector>

namespace pelt {

// A map image read at uv (MapsDesc: v up, repeated, bilinear).
struct UvMap {
  Image image;
  Vec3 at(Vec2 uv) const;  // RGB (gray repeated); alpha ignored
};

struct LoadedObject {
  size_t index = 0;  // in SceneDesc::objects
  uint32_t first_triangle = 0, triangle_count = 0;
  std::string mesh_file;
  std::optional<UvMap> density, length, tilt, color;
  float length_max = 1;
  // A groom: per kept strand, root and tip in world space and length (world units).
  std::string groom_file;
  std::vector<Vec3> roots, tips;
  std::vector<float> lengths;
  size_t zero_length = 0;  // strands of zero length left out
  float max_distance = 0;  // world units
};

struct SceneObjects {
  Mesh mesh;
  std::vector<LoadedObject> objects;  // in mesh order (sampled objects first)
  uint32_t sampled_triangles = 0;     // mesh.triangles[0, this) are sampled
  bool any_maps = false, any_groom = false;
};

// Loads, transforms and concatenates; reads maps and strands. Throws InputError naming the
// scene file and the key (`objects.1.maps.density`), or the bad file.
SceneObjects load_objects(const SceneDesc& desc);

// The points of all objects: `sampling.count` samples over the sampled triangles, maps applied,
// tilts from `tilt` (or the tilt maps), then the groom roots (per strand: the root projected onto
// the object's nearest triangle, the tilt along the root-to-tip chord, the size scale = strand
// length / `nominal_length`). Fills scale / tint only when some object needs them.
SurfacePoints make_points(const SceneObjects& objects, const SamplingDesc& sampling, const TiltDesc& tilt,
                          float nominal_length, const std::string& scene_file, ProgressRange progress = {});

// The world transform applied to a mesh in place (normals by the inverse transpose).
void transform_mesh(Mesh& mesh, const Mat4& m);

}  // namespace pelt
