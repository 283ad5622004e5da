#pragma once
// Sampling points on a mesh surface (§4.2: the micropolygons stand at points "uniformly sampled
// from the surface model"). Two methods, both area-uniform and deterministic for a seed on any
// thread count:
//  - Random: independent points, triangle chosen with probability proportional to its area
//    (Walker/Vose alias table), position uniform inside it;
//  - BlueNoise: sample elimination (Yuksel 2015, "Sample Elimination for Generating Poisson Disk
//    Sample Sets"): 5x as many random candidates, then the most crowded candidate is removed
//    until `count` remain, which spreads the points evenly (docs/sampling.md has the numbers).

#include <pelt/core/math.h>
#include <pelt/core/names.h>
#include <pelt/core/progress.h>
#include <pelt/geometry/mesh.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pelt {

// The scene file's "sampling" section (docs/scene.md).
enum class SamplingMethod { Random, BlueNoise };
inline constexpr auto kSamplingMethodNames = name_table<SamplingMethod>(
    {{SamplingMethod::Random, "random"}, {SamplingMethod::BlueNoise, "blue_noise"}});
struct SamplingDesc {
  int64_t count = 10230;  // the paper's bunny (§5)
  SamplingMethod method = SamplingMethod::BlueNoise;
  uint64_t seed = 1;
};

// One sampling point, gathered from a SurfacePoints (for tests and tools; the renderer reads the
// arrays directly).
struct SurfacePoint {
  Vec3 position;
  uint32_t triangle = 0;
  Vec3 bary;         // barycentric weights of the triangle's vertices (x, y, z), summing to 1
  Vec3 normal;       // smooth normal interpolated from the vertex normals, unit
  Vec3 face_normal;  // the triangle's geometric normal, unit
  Vec2 uv{0};        // interpolated texture coordinate; (0, 0) when the mesh has none
  Vec3 tilt;         // unit tilt direction (sampling/tilt.h); the smooth normal until computed
};

// Sampling points as a structure of arrays: every array has size() entries (uv: none when the
// mesh has no uvs), index i of each array describes point i. Per frame the renderer streams
// position, normal and tilt for 10^4..10^6 points; keeping each attribute contiguous (12 bytes a
// point, no padding) lets that loop read only what it uses. Points are ordered by triangle index
// (ties in generation order), which keeps neighbouring points near each other in memory for
// meshes whose faces are stored coherently, as scanned and remeshed models are.
struct SurfacePoints {
  std::vector<Vec3> position;
  std::vector<Vec3> normal;       // unit, smooth
  std::vector<Vec3> face_normal;  // unit
  std::vector<Vec3> tilt;         // unit
  std::vector<Vec3> bary;         // barycentric weights, summing to 1
  std::vector<Vec2> uv;           // empty unless has_uv
  std::vector<uint32_t> triangle;
  bool has_uv = false;
  // Optional per-point attributes of grooms and maps (scene/object_desc.h), each either empty
  // (every point 1 / white) or size() entries; resize() leaves them alone.
  std::vector<float> scale;  // micropolygon size as a multiple of micropolygons.size
  std::vector<Vec3> tint;    // linear RGB multiplying the unit's gray

  size_t size() const { return position.size(); }
  bool empty() const { return position.empty(); }
  SurfacePoint operator[](size_t i) const;
  // Resizes every array (uv only when has_uv).
  void resize(size_t n);
};

// Area-uniform sampling of desc.count points on `mesh` by desc.method, seeded by desc.seed.
// The same mesh, desc and seed give bit-identical output on any thread count. Tilts are set to
// the smooth normal; compute_tilts() (sampling/tilt.h) fills them. Throws MemoryLimitError when
// the points (or the blue-noise candidates) would not fit under the memory ceiling; with `file`
// (the scene desc came from) given, that and a count too large for blue noise are InputErrors
// naming it and sampling.count. `progress` is advanced through every phase of the run (without
// one, a large blue-noise run shows its own bar).
SurfacePoints sample_surface(const Mesh& mesh, const SamplingDesc& desc, const std::string& file = {},
                             ProgressRange progress = {});

// The triangle-selection table: Walker's alias method built with Vose's algorithm, O(1) a draw.
// Exposed so tests can check it and benchmarks can time it.
class AreaSampler {
 public:
  explicit AreaSampler(const Mesh& mesh);
  // A triangle index with probability area / total area, from two uniforms in [0, 1).
  uint32_t pick(uint32_t column, float coin) const { return coin < prob_[column] ? column : alias_[column]; }
  uint32_t size() const { return uint32_t(prob_.size()); }
  double total_area() const { return total_area_; }
  // The probability pick() returns triangle t (for tests): reconstructed from the table.
  std::vector<double> probabilities() const;

 private:
  std::vector<float> prob_;
  std::vector<uint32_t> alias_;
  double total_area_ = 0;
};

// Yuksel's maximum Poisson-disk radius for `count` points on `area`: the radius of hexagonal
// packing, r_max = sqrt(area / (2 sqrt(3) count)). Blue-noise minimum distances are reported
// relative to 2 r_max (the packing's spacing) in docs/sampling.md.
double poisson_radius(double area, size_t count);

}  // namespace pelt
