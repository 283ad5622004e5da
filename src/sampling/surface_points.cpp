#include <pelt/sampling/surface_points.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/parallel.h>
#include <pelt/core/progress.h>
#include <pelt/core/rng.h>

#include "point_grid.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

namespace pelt {

SurfacePoint SurfacePoints::operator[](size_t i) const {
  SurfacePoint p;
  p.position = position[i];
  p.triangle = triangle[i];
  p.bary = bary[i];
  p.normal = normal[i];
  p.face_normal = face_normal[i];
  if (has_uv) p.uv = uv[i];
  p.tilt = tilt[i];
  return p;
}

void SurfacePoints::resize(size_t n) {
  position.resize(n);
  normal.resize(n);
  face_normal.resize(n);
  tilt.resize(n);
  bary.resize(n);
  triangle.resize(n);
  uv.resize(has_uv ? n : 0);
}

double poisson_radius(double area, size_t count) {
  return std::sqrt(area / (2.0 * std::sqrt(3.0) * double(std::max<size_t>(count, 1))));
}

// Vose's alias method: columns start with probability T * area / total; columns below 1 are
// topped up by an alias from those above, in a fixed order, so the table is deterministic.
AreaSampler::AreaSampler(const Mesh& mesh) {
  const size_t n = mesh.triangles.size();
  PELT_CHECK(n > 0 && n < std::numeric_limits<uint32_t>::max()) << n << " triangles";
  check_allocation(checked_mul(n, sizeof(double) + 2 * sizeof(uint32_t) + sizeof(float) + sizeof(uint32_t)),
                   "triangle alias table");
  std::vector<double> scaled(n);
  total_area_ = 0;
  for (size_t t = 0; t < n; ++t) total_area_ += scaled[t] = mesh.triangle_area(t);
  PELT_CHECK(total_area_ > 0) << "mesh without area";
  for (double& s : scaled) s *= double(n) / total_area_;
  prob_.assign(n, 1.0f);
  alias_.resize(n);
  for (size_t t = 0; t < n; ++t) alias_[t] = uint32_t(t);
  std::vector<uint32_t> small, large;
  for (size_t t = 0; t < n; ++t) (scaled[t] < 1.0 ? small : large).push_back(uint32_t(t));
  while (!small.empty() && !large.empty()) {
    const uint32_t s = small.back(), l = large.back();
    small.pop_back();
    prob_[s] = float(scaled[s]);
    alias_[s] = l;
    scaled[l] -= 1.0 - scaled[s];
    if (scaled[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // Whatever is left is 1 up to rounding: keeps itself with certainty (prob 1, alias self).
}

std::vector<double> AreaSampler::probabilities() const {
  const size_t n = prob_.size();
  std::vector<double> p(n, 0.0);
  for (size_t t = 0; t < n; ++t) {
    p[t] += double(prob_[t]) / double(n);
    p[alias_[t]] += (1.0 - double(prob_[t])) / double(n);
  }
  return p;
}

namespace {

// Points are drawn in fixed chunks, each from its own generator, so the draws never depend on
// how parallel_for schedules them.
constexpr size_t kChunk = 4096;

// Barycentrics of a uniform point in a triangle from two uniforms (the square-root warp):
// b = (1 - sqrt(u1), sqrt(u1) (1 - u2), sqrt(u1) u2).
inline Vec3 uniform_bary(float u1, float u2) {
  const float s = std::sqrt(u1);
  const float b1 = s * (1.0f - u2), b2 = s * u2;
  return Vec3(1.0f - b1 - b2, b1, b2);
}

// One drawn point: its triangle and barycentrics (16 bytes, so sorting moves one record).
struct Draw {
  uint32_t tri;
  Vec3 bary;
};

// Draws `n` points, deterministic for `seed`.
std::vector<Draw> draw_random(const Mesh& mesh, size_t n, uint64_t seed) {
  const AreaSampler sampler(mesh);
  std::vector<Draw> out(n);
  const uint64_t base = mix64(seed);
  const uint32_t columns = sampler.size();
  parallel_for(n, kChunk, [&](size_t begin, size_t end) {
    for (size_t c0 = begin - begin % kChunk; c0 < end; c0 += kChunk) {
      Rng rng(mix64(base + c0 / kChunk));
      // A chunk's stream always starts at its first index, whatever part of it this call covers.
      for (size_t i = c0; i < std::min(end, c0 + kChunk); ++i) {
        const uint32_t column = rng.below(columns);
        const float coin = rng.uniform();
        const float u1 = rng.uniform(), u2 = rng.uniform();
        if (i < begin) continue;
        out[i] = Draw{sampler.pick(column, coin), uniform_bary(u1, u2)};
      }
    }
  });
  return out;
}

// Stable LSD radix sort of draws by triangle, 11 bits a pass (two passes below 4M triangles):
// each pass streams through the records, unlike a gather by a permutation.
void sort_by_triangle(std::vector<Draw>& d, size_t triangles) {
  const int bits = std::max(1, int(std::bit_width(uint64_t(std::max<size_t>(triangles, 2) - 1))));
  constexpr int kDigit = 11;
  constexpr uint32_t kMask = (1u << kDigit) - 1;
  std::vector<Draw> tmp(d.size());
  for (int shift = 0; shift < bits; shift += kDigit) {
    std::vector<size_t> count(size_t(kMask) + 2, 0);
    for (const Draw& x : d) ++count[((x.tri >> shift) & kMask) + 1];
    for (size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
    for (const Draw& x : d) tmp[count[(x.tri >> shift) & kMask]++] = x;
    d.swap(tmp);
  }
}

inline Vec3 interpolate(const std::vector<Vec3>& attr, const glm::uvec3& t, const Vec3& b) {
  return b.x * attr[t.x] + b.y * attr[t.y] + b.z * attr[t.z];
}

inline Vec3 face_normal_of(const Mesh& mesh, const glm::uvec3& t) {
  const Vec3 n =
      glm::cross(mesh.positions[t.y] - mesh.positions[t.x], mesh.positions[t.z] - mesh.positions[t.x]);
  return normalize_or(n, Vec3(0, 0, 1), 0.0f);
}

// The smooth normal at barycentrics b; the face normal where the vertex normals cancel.
inline Vec3 smooth_normal(const Mesh& mesh, const glm::uvec3& t, const Vec3& b, const Vec3& fn) {
  return normalize_or(interpolate(mesh.normals, t, b), fn);
}

// Builds the output from draws listed in generation order: sorted by triangle (stable), then
// every attribute in parallel.
SurfacePoints assemble(const Mesh& mesh, std::vector<Draw> draws) {
  sort_by_triangle(draws, mesh.triangles.size());
  const size_t n = draws.size();
  SurfacePoints out;
  out.has_uv = mesh.has_uvs();
  out.resize(n);
  parallel_for(n, 1 << 14, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const glm::uvec3& t = mesh.triangles[draws[i].tri];
      const Vec3 w = draws[i].bary;
      out.triangle[i] = draws[i].tri;
      out.bary[i] = w;
      out.position[i] = interpolate(mesh.positions, t, w);
      const Vec3 fn = face_normal_of(mesh, t);
      out.face_normal[i] = fn;
      out.normal[i] = out.tilt[i] = smooth_normal(mesh, t, w, fn);
      if (out.has_uv) out.uv[i] = w.x * mesh.uvs[t.x] + w.y * mesh.uvs[t.y] + w.z * mesh.uvs[t.z];
    }
  });
  return out;
}

size_t bytes_per_point(const Mesh& mesh) {
  return 6 * sizeof(Vec3) + sizeof(uint32_t) + (mesh.has_uvs() ? sizeof(Vec2) : 0) + sizeof(uint32_t);
}

// w(d) of the elimination below, between grid slots a and b.
struct EliminationWeight {
  const std::vector<Vec3>& p;  // positions by grid slot
  float d_min, d_max;
  float operator()(uint32_t a, uint32_t b) const {
    const Vec3 d = p[a] - p[b];
    const float x = 1.0f - std::max(std::sqrt(glm::dot(d, d)), d_min) / d_max;
    const float x2 = x * x, x4 = x2 * x2;
    return x4 * x4;
  }
};

// Per grid slot, its neighbours (neighbours[first[s]] to neighbours[first[s + 1]]).
struct NeighbourLists {
  std::vector<size_t> first;
  std::vector<uint32_t> neighbours;
};

// Neighbour lists (slots within d_max whose normals agree), built once in slot order: slots
// sharing a cell are consecutive, so the 27 cell look-ups are done once a cell, and the
// elimination below never touches the grid's hash table.
NeighbourLists neighbour_lists(const PointGrid& grid, const std::vector<Vec3>& n, float d_max2) {
  const std::vector<Vec3>& p = grid.sorted();
  const size_t m = p.size();
  constexpr size_t kListChunk = 1 << 14;
  const size_t chunks = (m + kListChunk - 1) / kListChunk;
  std::vector<std::vector<uint32_t>> chunk_lists(chunks);
  std::vector<uint32_t> counts(m);
  parallel_for(m, kListChunk, [&](size_t b, size_t e) {
    std::vector<uint32_t>& list = chunk_lists[b / kListChunk];
    list.reserve((e - b) * 20);
    uint32_t ranges[27][2];
    int nr = 0;
    glm::ivec3 cell(-1);
    for (size_t s = b; s < e; ++s) {
      const glm::ivec3 c = grid.cell_of(p[s]);
      if (s == b || c != cell) nr = grid.ranges_near(cell = c, ranges);
      const size_t before = list.size();
      for (int k = 0; k < nr; ++k)
        for (uint32_t o = ranges[k][0]; o < ranges[k][1]; ++o) {
          const Vec3 d = p[o] - p[s];
          if (o != s && glm::dot(d, d) < d_max2 && glm::dot(n[o], n[s]) > 0.0f) list.push_back(o);
        }
      counts[s] = uint32_t(list.size() - before);
    }
  });
  NeighbourLists out;
  out.first.assign(m + 1, 0);
  for (size_t s = 0; s < m; ++s) out.first[s + 1] = out.first[s] + counts[s];
  counts = {};
  check_allocation(checked_mul(out.first[m], sizeof(uint32_t)), "blue-noise neighbour lists");
  out.neighbours.resize(out.first[m]);
  parallel_for(chunks, 1, [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      std::copy(chunk_lists[c].begin(), chunk_lists[c].end(),
                out.neighbours.begin() + ptrdiff_t(out.first[c * kListChunk]));
      chunk_lists[c] = {};
    }
  });
  return out;
}

// Removes the heaviest candidates until `keep` remain; returns which slots were removed.
//
// The most crowded candidate is found with a bucket queue: weights are filed in kLevels equal
// steps of [0, max weight], each level a stack. Weights only decrease, so a candidate is not
// re-filed when its weight drops; when it comes off the top level's stack with a weight that
// now belongs lower, it is pushed there instead of removed. The removed candidate is thus
// always within max/kLevels of the heaviest. An exact (lazily updated 4-ary) heap took twice
// the time on the full bunny at 10^5 points (0.92 s against 0.47 s of CPU) for the same
// spacing to three digits (min / 2 r_max 0.692, cv 0.076). The order is fixed by the
// candidates alone, never by threads.
std::vector<uint8_t> remove_heaviest(std::vector<float>& w, const NeighbourLists& lists,
                                     const EliminationWeight& weight, size_t keep, ProgressRange progress) {
  const size_t m = w.size();
  constexpr size_t kLevels = 1 << 16;
  float w_top = 0;
  for (float v : w) w_top = std::max(w_top, v);
  const float to_level = w_top > 0 ? float(kLevels) / w_top : 0.0f;
  auto level_of = [&](float v) -> size_t {
    const float l = v * to_level;
    return l <= 0.0f ? 0 : std::min(kLevels - 1, size_t(l));
  };
  std::vector<std::vector<uint32_t>> stacks(kLevels);
  for (size_t s = m; s-- > 0;) stacks[level_of(w[s])].push_back(uint32_t(s));  // lower slots on top

  std::vector<uint8_t> removed(m, 0);
  const size_t removals = m - keep;
  progress.at(0.5);
  const ProgressRange removing = progress.part(0.5, 1.0);
  const size_t step = std::max<size_t>(1024, removals / 64);
  size_t top = kLevels - 1;
  for (size_t r = 0; r < removals;) {
    while (stacks[top].empty()) --top;  // never passes level 0: keep > 0 candidates remain filed
    const uint32_t s = stacks[top].back();
    stacks[top].pop_back();
    const size_t now = level_of(w[s]);
    if (now < top) {
      stacks[now].push_back(s);
      continue;
    }
    removed[s] = 1;
    // Removed neighbours are lowered too: they are filed nowhere any more, so it is harmless and
    // saves a random read a neighbour.
    for (size_t k = lists.first[s]; k < lists.first[s + 1]; ++k)
      w[lists.neighbours[k]] -= weight(s, lists.neighbours[k]);
    ++r;
    if (r % step == 0) removing.at(double(r) / double(removals));
  }
  progress.at(1.0);
  return removed;
}

// Sample elimination (Yuksel 2015). Each candidate i has weight W_i = sum over neighbours j
// within 2 r_max of w(d_ij) = (1 - max(d_ij, d_min) / (2 r_max))^8, with d_min = 2 r_max (1 -
// (N/M)^1.5) 0.65 (the paper's weight limiting, which stops near-coincident pairs from dominating).
// The candidate of largest weight is removed and its neighbours' weights lowered, until `keep`
// remain (the largest to within 1/65536 of the largest weight: see the bucket queue above). Distances are
// Euclidean (fine for radii small against the curvature); pairs whose smooth normals point apart (n_i . n_j
// <= 0) do not interact, so the two sides of a thin part (an ear) do not thin each other out.
std::vector<uint32_t> eliminate(const std::vector<Vec3>& pos, const std::vector<Vec3>& nrm, double area,
                                size_t keep, ProgressRange progress) {
  const size_t m = pos.size();
  const float d_max = float(2.0 * poisson_radius(area, keep));
  const float d_min = d_max * float((1.0 - std::pow(double(keep) / double(m), 1.5)) * 0.65);
  const PointGrid grid(pos, d_max);
  const std::vector<Vec3>& p = grid.sorted();  // everything below works on grid slots
  std::vector<Vec3> n(m);
  for (size_t s = 0; s < m; ++s) n[s] = nrm[grid.order()[s]];
  const EliminationWeight weight{p, d_min, d_max};
  const NeighbourLists lists = neighbour_lists(grid, n, d_max * d_max);

  progress.at(0.45);
  std::vector<float> w(m, 0.0f);
  parallel_for(m, 1 << 12, [&](size_t b, size_t e) {
    for (size_t s = b; s < e; ++s) {
      float sum = 0;
      for (size_t k = lists.first[s]; k < lists.first[s + 1]; ++k)
        sum += weight(uint32_t(s), lists.neighbours[k]);
      w[s] = sum;
    }
  });
  const std::vector<uint8_t> removed = remove_heaviest(w, lists, weight, keep, progress);

  std::vector<uint32_t> kept;
  kept.reserve(keep);
  for (size_t s = 0; s < m; ++s)
    if (!removed[s]) kept.push_back(grid.order()[s]);
  std::sort(kept.begin(), kept.end());  // generation order, for assemble()'s stable sort
  return kept;
}

}  // namespace

namespace {

constexpr size_t kOversample = 5;  // Yuksel's recommended candidate ratio

SurfacePoints sample(const Mesh& mesh, const SamplingDesc& desc, const std::string& file,
                     ProgressRange progress) {
  const size_t count = size_t(desc.count);
  if (desc.method == SamplingMethod::Random) {
    check_allocation(checked_mul(count, bytes_per_point(mesh) + 2 * sizeof(Draw)), "sampling points");
    std::vector<Draw> draws = draw_random(mesh, count, desc.seed);
    progress.at(0.6);
    return assemble(mesh, std::move(draws));
  }

  const size_t m = checked_mul(count, kOversample);
  if (m >= std::numeric_limits<uint32_t>::max())
    throw InputError(file, "sampling.count: " + std::to_string(count) +
                               " is too large for blue_noise (at most " +
                               std::to_string((std::numeric_limits<uint32_t>::max() - 1) / kOversample) +
                               "); use method random");
  // Candidates (triangle, barycentrics, position, normal), the grid (about 64 bytes a candidate),
  // the neighbour lists (about 18 a candidate, held twice while they are gathered), weights and
  // the queue, and the output.
  check_allocation(checked_mul(m, sizeof(Draw) + 2 * sizeof(Vec3) + 64 + 2 * 20 * sizeof(uint32_t) + 24) +
                       checked_mul(count, bytes_per_point(mesh)),
                   "blue-noise candidates");
  // The phases' shares of the bar, roughly their shares of the time.
  const std::vector<Draw> candidates = draw_random(mesh, m, desc.seed);
  progress.at(0.1);
  std::vector<Vec3> pos(m), nrm(m);
  parallel_for(m, 1 << 14, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Draw& d = candidates[i];
      const glm::uvec3& t = mesh.triangles[d.tri];
      pos[i] = interpolate(mesh.positions, t, d.bary);
      nrm[i] = smooth_normal(mesh, t, d.bary, face_normal_of(mesh, t));
    }
  });
  progress.at(0.15);
  const std::vector<uint32_t> kept =
      eliminate(pos, nrm, mesh.surface_area(), count, progress.part(0.15, 0.95));
  std::vector<Draw> chosen(kept.size());
  for (size_t k = 0; k < kept.size(); ++k) chosen[k] = candidates[kept[k]];
  return assemble(mesh, std::move(chosen));
}

}  // namespace

SurfacePoints sample_surface(const Mesh& mesh, const SamplingDesc& desc, const std::string& file,
                             ProgressRange progress) {
  PELT_CHECK(desc.count > 0) << "count " << desc.count;
  PELT_CHECK(!mesh.triangles.empty() && mesh.normals.size() == mesh.positions.size());
  // Large blue-noise runs show their own bar when the caller gave none.
  std::optional<Progress> own;
  if (!progress.progress && desc.method == SamplingMethod::BlueNoise &&
      size_t(desc.count) >= (size_t(1) << 21) / kOversample)
    progress = {&own.emplace("sampling " + std::to_string(desc.count) + " points", 1000)};
  try {
    SurfacePoints p = sample(mesh, desc, file, progress);
    progress.at(1.0);
    return p;
  } catch (const MemoryLimitError& e) {
    if (file.empty()) throw;
    throw InputError(file, std::string("sampling.count: ") + e.what());
  }
}

}  // namespace pelt
