#pragma once
// The scene file's objects (docs/scene.md, "Objects, grooms and maps"): each is a mesh placed by a
// transform, covered either by sampled points (the scene's sampling and tilt, optionally shaped
// by maps read at each point's uv) or by the roots of a groom's strands. The single-`mesh` form
// of a scene is one object. Scene (scene/scene.h) concatenates the transformed meshes and their
// points into one mesh and one point set rendered with the scene's one material.

#include <pelt/core/math.h>
#include <pelt/geometry/mesh.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pelt {

// The scene file's "mesh" section.
struct MeshDesc {
  std::filesystem::path path;  // OBJ, PLY, OFF or glTF
  // Computed normals are joined across seams (vertices at one position) where the faces meet at
  // less than this angle (geometry/mesh.h).
  float crease_deg = MeshOptions{}.crease_deg;
};

// Per-surface maps read at each sampling point's uv (u to the right, v up: uv (0, 0) is the
// image's bottom-left corner; repeated outside [0, 1]; bilinear). Empty path = no map.
struct MapsDesc {
  // Kept probability (the map's first channel, 8-bit values linear in [0, 1]): each sampled point
  // is dropped with probability 1 - map (rejection from the uniform sampler).
  std::filesystem::path density;
  // Micropolygon size scale = map (first channel, linear) x length_max; 0 = no strand there.
  std::filesystem::path length;
  float length_max = 1.0f;
  // Tangent-space tilt direction as RGB (2 c - 1, linear): r along the surface's dP/du, g along
  // n x r, b along the normal; replaces the tilt field where the map is given.
  std::filesystem::path tilt;
  // Tint (sRGB, decoded to linear) multiplying the unit's gray per micropolygon.
  std::filesystem::path color;

  bool any() const { return !density.empty() || !length.empty() || !tilt.empty() || !color.empty(); }
};

// A groom: the object's points are the roots of a strand file's strands instead of samples.
struct GroomDesc {
  std::filesystem::path strands;  // .tfx (strands/tfx.h); empty = no groom
  int64_t stride = 1;             // every stride-th strand (a subsample of a dense groom)
  // A root farther than this from the mesh (fraction of the object's length) is an error.
  float max_distance = 0.02f;
};

struct ObjectDesc {
  std::string key;  // its key path in the scene file, for messages: "" or "objects.1."
  MeshDesc mesh;
  // Object to world, applied to the mesh (and to the groom's strands, which are in the mesh's
  // coordinates): T * R * S from "translate", "rotate_deg" (x, then y, then z, about the origin)
  // and "scale", or a row-major 4x4 "matrix". Normals take the inverse transpose.
  Mat4 transform{1.0f};
  MapsDesc maps;
  GroomDesc groom;
};

}  // namespace pelt
