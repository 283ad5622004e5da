#include "object_file.h"

#include <cmath>
#include <string>

namespace pelt {
namespace {

void read_mesh_key(JsonReader& r, MeshDesc& d) {
  if (r.is_string("mesh")) {
    // Shorthand: "mesh": "path/to.obj"
    d.path = r.file_path("mesh");
    return;
  }
  if (!r.has("mesh")) r.fail("mesh", "a mesh (\"mesh\": {\"path\": ...})");
  JsonReader m = r.object("mesh");
  d.path = m.file_path("path");
  if (d.path.empty()) m.fail("path", "a mesh file path");
  d.crease_deg = float(m.number("crease_deg", d.crease_deg, 0.0, 180.0));
  m.finish();
}

// A row-major 4x4 matrix (glm is column-major: element (row i, column j) goes to m[j][i]), affine
// and keeping orientation, so the mesh's winding still says which side is the front.
Mat4 read_matrix(JsonReader& t) {
  const auto v = t.numbers("matrix", {}, -1e12, 1e12, 16);
  if (v.size() != 16) t.fail("matrix", "16 numbers (a row-major 4x4 matrix)");
  Mat4 m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[j][i] = float(v[size_t(i * 4 + j)]);
  if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1)
    t.fail("matrix", "an affine matrix (last row 0 0 0 1)");
  if (!(glm::determinant(Mat3(m)) > 1e-12f))
    t.fail("matrix", "a matrix with a positive determinant (no mirroring, not singular)");
  return m;
}

// T * Rz * Ry * Rx * S: scaled, then turned about x, y and z, then moved.
Mat4 read_trs(JsonReader& t) {
  Vec3 scale(1.0f);
  if (t.is_number("scale")) {
    scale = Vec3(float(t.number("scale", 1.0, 1e-9, 1e9)));
  } else if (t.has("scale")) {
    const auto s = t.numbers("scale", {}, 1e-9, 1e9, 3);
    if (s.size() != 3) t.fail("scale", "a positive number or 3 positive numbers");
    scale = Vec3(float(s[0]), float(s[1]), float(s[2]));
  }
  const Vec3 r = t.vec3("rotate_deg").value_or(Vec3(0));
  const Vec3 tr = t.vec3("translate").value_or(Vec3(0));
  if (!all_finite(r) || !all_finite(tr)) t.fail("translate", "finite numbers");
  Mat4 m = glm::translate(Mat4(1.0f), tr);
  m = glm::rotate(m, radians(r.z), Vec3(0, 0, 1));
  m = glm::rotate(m, radians(r.y), Vec3(0, 1, 0));
  m = glm::rotate(m, radians(r.x), Vec3(1, 0, 0));
  return glm::scale(m, scale);
}

Mat4 read_transform(JsonReader& parent) {
  if (!parent.has("transform")) return Mat4(1.0f);
  JsonReader t = parent.object("transform");
  Mat4 m(1.0f);
  if (t.has("matrix")) {
    for (const char* k : {"translate", "rotate_deg", "scale"})
      if (t.has(k)) t.fail(k, "no translate, rotate_deg or scale beside a matrix (one or the other)");
    m = read_matrix(t);
  } else {
    m = read_trs(t);
  }
  t.finish();
  return m;
}

void read_maps(JsonReader r, MapsDesc& d) {
  d.density = r.file_path("density");
  d.length = r.file_path("length");
  d.length_max = float(r.number("length_max", d.length_max, 1e-3, 1e3));
  d.tilt = r.file_path("tilt");
  d.color = r.file_path("color");
  r.finish();
}

void read_groom(JsonReader r, GroomDesc& d) {
  d.strands = r.file_path("strands");
  if (d.strands.empty()) r.fail("strands", "a .tfx strand file path");
  d.stride = r.integer("stride", d.stride, 1, int64_t(1) << 30);
  d.max_distance = float(r.number("max_distance", d.max_distance, 0.0, 10.0));
  r.finish();
}

// What an object holds beside its mesh, from `r` (an entry of `objects`, or the top level).
void read_object_parts(JsonReader& r, ObjectDesc& o) {
  read_mesh_key(r, o.mesh);
  o.transform = read_transform(r);
  read_maps(r.object("maps"), o.maps);
  if (r.has("groom")) read_groom(r.object("groom"), o.groom);
  if (o.maps.any() && !o.groom.strands.empty())
    r.fail("maps", "no maps beside a groom (the groom gives the points' density, length and tilt)");
}

}  // namespace

void read_objects(JsonReader& r, SceneDesc& s) {
  s.objects.clear();
  if (!r.has("objects")) {
    ObjectDesc o;
    read_object_parts(r, o);
    s.objects.push_back(std::move(o));
  } else {
    for (const char* k : {"mesh", "transform", "maps", "groom"})
      if (r.has(k)) r.fail(k, std::string("no top-level ") + k + " beside objects (each object has its own)");
    for (JsonReader& e : r.object_array("objects")) {
      ObjectDesc o;
      o.key = e.path() + ".";
      read_object_parts(e, o);
      e.finish();
      s.objects.push_back(std::move(o));
    }
    if (s.objects.empty()) r.fail("objects", "a non-empty array of objects");
  }
  s.mesh = s.objects.front().mesh;
}

}  // namespace pelt
