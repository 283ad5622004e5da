// glTF 2.0: .gltf (JSON, with buffers in files beside it or in base64 data: URIs) and .glb (a
// binary container of a JSON chunk and a BIN chunk).
//
// The scene graph is applied as a viewer shows it: the nodes of the default scene (`scene`, else
// scenes[0]; with no scenes, every node that is no node's child) are walked from the roots, each
// node's `matrix`, or translation · rotation · scale, composed with its parents', and every mesh
// a node holds is added with that transform: positions by the matrix, normals by its inverse
// transpose, winding reversed where the transform mirrors. A file whose nodes hold no mesh gives
// all of its meshes untransformed.
//
// Primitives of mode TRIANGLES (4, the default), TRIANGLE_STRIP (5) and TRIANGLE_FAN (6) are
// read; points and lines are skipped. Attributes: POSITION, NORMAL, TEXCOORD_0, with float
// components or the integer ones KHR_mesh_quantization allows (normalized or not); indices of
// unsigned byte, short or int, or none (consecutive vertices). Texture coordinates are turned to
// pelt's (and OBJ's) bottom-left origin: v = 1 - v_gltf. Sparse accessors, accessors without a
// bufferView and compressed geometry (Draco, meshopt) are refused with a message.
//
// Every index, offset, stride and count is checked against the arrays and the buffer sizes
// before it is used, and messages name the JSON place ("accessors[2].count: ...").

#include <pelt/geometry/mesh.h>

#include <pelt/core/bytes.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/json_reader.h>

#include <bit>
#include <cctype>
#include <cstring>
#include <limits>
#include <optional>

namespace fs = std::filesystem;

namespace pelt {
namespace {

constexpr uint64_t kMax = std::numeric_limits<uint64_t>::max();

uint64_t sat_add(uint64_t a, uint64_t b) {
  return a > kMax - b ? kMax : a + b;
}
uint64_t sat_mul(uint64_t a, uint64_t b) {
  return a != 0 && b > kMax / a ? kMax : a * b;
}

uint16_t le16(const unsigned char* p) {
  return uint16_t(p[0] | p[1] << 8);
}

float to_float(double d) {
  if (d > double(std::numeric_limits<float>::max())) return std::numeric_limits<float>::infinity();
  if (d < -double(std::numeric_limits<float>::max())) return -std::numeric_limits<float>::infinity();
  return float(d);
}

// A short rendering of a JSON value for messages; never walks into arrays or objects.
std::string describe(const Json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  std::string s = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::string idx(const char* array, size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

int base64_value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+') return 62;
  if (c == '/') return 63;
  return -1;
}

std::string percent_decode(const std::string& s) {
  auto hex = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0) {
      out.push_back(char(hex(s[i + 1]) * 16 + hex(s[i + 2])));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

// "http:", "file:", ...: a URI scheme (two letters or more, so "C:" stays a path).
bool has_scheme(const std::string& u) {
  const size_t colon = u.find(':');
  if (colon == std::string::npos || colon < 2) return false;
  if (!std::isalpha(static_cast<unsigned char>(u[0]))) return false;
  for (size_t i = 1; i < colon; ++i) {
    const unsigned char c = static_cast<unsigned char>(u[i]);
    if (!std::isalnum(c) && c != '+' && c != '-' && c != '.') return false;
  }
  return true;
}

// A typed view of an accessor's elements, checked to lie inside its buffer.
struct Accessor {
  const unsigned char* data = nullptr;
  size_t count = 0;
  size_t stride = 0;
  uint64_t component = 0;  // componentType
  size_t component_size = 0;
  bool normalized = false;

  float get(size_t i, size_t c) const {
    const unsigned char* p = data + i * stride + c * component_size;
    switch (component) {
      case 5126:
        return std::bit_cast<float>(le_u32(p));
      case 5121:
        return normalized ? float(p[0]) / 255.0f : float(p[0]);
      case 5120:
        return normalized ? std::max(float(int8_t(p[0])) / 127.0f, -1.0f) : float(int8_t(p[0]));
      case 5123:
        return normalized ? float(le16(p)) / 65535.0f : float(le16(p));
      case 5122:
        return normalized ? std::max(float(int16_t(le16(p))) / 32767.0f, -1.0f) : float(int16_t(le16(p)));
      default:
        return normalized ? float(double(le_u32(p)) / 4294967295.0) : float(le_u32(p));
    }
  }
  uint32_t index(size_t i) const {
    const unsigned char* p = data + i * stride;
    if (component == 5121) return p[0];
    if (component == 5123) return le16(p);
    return le_u32(p);
  }
};

enum Components : unsigned { kAny = 0, kIndexTypes = 1 };

class Gltf {
 public:
  Gltf(const Json& doc, const std::string& file, fs::path base_dir, std::optional<std::string_view> bin)
      : doc_(doc), file_(file), base_dir_(std::move(base_dir)), bin_(bin) {
    for (const char* name : {"accessors", "bufferViews", "buffers", "meshes", "nodes", "scenes"}) {
      const Json* a = member(doc_, name);
      if (a && !a->is_array()) fail(name, "expected an array, got " + describe(*a));
    }
    const size_t nb = array("buffers").size();
    storage_.resize(nb);
    buffers_.resize(nb);
  }

  RawMesh read() {
    for (const auto& [mesh, m] : instances()) add_mesh(mesh, m);
    if (triangle_primitives_ == 0) {
      fail("", "the file has no triangle primitives" +
                   (other_primitives_ ? " (" + std::to_string(other_primitives_) +
                                            " other primitives skipped: points, lines or no POSITION)"
                                      : std::string()));
    }
    if (!any_normals_) raw_.normals.clear();
    if (!any_uvs_) raw_.uvs.clear();
    return std::move(raw_);
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(file_, where.empty() ? what : where + ": " + what);
  }

  static std::string path(const std::string& where, const char* key) {
    return where.empty() ? std::string(key) : where + "." + key;
  }

  static const Json* member(const Json& obj, const char* key) {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    return it == obj.end() || it->is_null() ? nullptr : &*it;
  }

  const Json& array(const char* name) const {
    static const Json kEmpty = Json::array();
    const Json* a = member(doc_, name);
    return a ? *a : kEmpty;
  }

  const Json& object_at(const char* name, size_t i) const {
    const Json& e = array(name)[i];
    if (!e.is_object()) fail(idx(name, i), "expected an object, got " + describe(e));
    return e;
  }

  uint64_t as_uint(const Json& v, const std::string& where) const {
    if (v.is_number_unsigned()) return v.get<uint64_t>();
    if (v.is_number_float()) {
      const double d = v.get<double>();
      if (d >= 0 && d < 18446744073709551616.0 && std::floor(d) == d) return uint64_t(d);
    }
    fail(where, "expected a non-negative integer, got " + describe(v));
  }

  uint64_t uint(const Json& obj, const std::string& where, const char* key,
                std::optional<uint64_t> fallback) const {
    const Json* v = member(obj, key);
    if (!v) {
      if (fallback) return *fallback;
      fail(where, std::string("the required key '") + key + "' is missing");
    }
    return as_uint(*v, path(where, key));
  }

  // An index into the top-level array `target`.
  size_t index_value(const Json& v, const std::string& where, const char* target) const {
    const uint64_t i = as_uint(v, where);
    const size_t n = array(target).size();
    if (i >= n) {
      fail(where, std::to_string(i) + " is out of range (" + target + " has " + std::to_string(n) +
                      (n == 1 ? " entry)" : " entries)"));
    }
    return size_t(i);
  }
  size_t index(const Json& obj, const std::string& where, const char* key, const char* target) const {
    const Json* v = member(obj, key);
    if (!v) fail(where, std::string("the required key '") + key + "' is missing");
    return index_value(*v, path(where, key), target);
  }

  std::vector<double> numbers(const Json& obj, const std::string& where, const char* key, size_t n) const {
    const Json* v = member(obj, key);
    std::vector<double> out;
    if (!v) return out;
    const std::string w = where + "." + key;
    if (!v->is_array() || v->size() != n)
      fail(w, "expected an array of " + std::to_string(n) + " numbers, got " + describe(*v));
    for (const Json& x : *v) {
      if (!x.is_number())
        fail(w, "expected an array of " + std::to_string(n) + " numbers, got an element " + describe(x));
      out.push_back(x.get<double>());
    }
    return out;
  }

  std::string base64(const std::string& s, size_t begin, const std::string& where) const {
    std::string out;
    out.reserve((s.size() - begin) / 4 * 3 + 3);
    uint32_t acc = 0;
    int bits = 0;
    size_t i = begin;
    for (; i < s.size() && s[i] != '='; ++i) {
      const int v = base64_value(s[i]);
      if (v < 0)
        fail(where, "invalid base64 character at offset " + std::to_string(i - begin) + " of the data");
      acc = ((acc << 6) | uint32_t(v)) & 0xFFFFFFu;
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        out.push_back(char((acc >> bits) & 0xFFu));
      }
    }
    for (; i < s.size(); ++i) {
      if (s[i] != '=') fail(where, "invalid base64: data after the '=' padding");
    }
    return out;
  }

  // The bytes of buffers[i] (its byteLength of them), loaded on first use.
  std::string_view buffer(size_t i) {
    if (buffers_[i]) return *buffers_[i];
    const std::string w = idx("buffers", i);
    const Json& b = object_at("buffers", i);
    const uint64_t length = uint(b, w, "byteLength", std::nullopt);
    std::string_view data;
    std::string source;
    const Json* uri = member(b, "uri");
    if (!uri) {
      if (!bin_) fail(w, "has no uri");
      if (i != 0) fail(w, "has no uri (only buffers[0] can be the GLB's BIN chunk)");
      data = *bin_;
      source = "the GLB's BIN chunk";
    } else {
      if (!uri->is_string()) fail(w + ".uri", "expected a string, got " + describe(*uri));
      const std::string& u = uri->get_ref<const std::string&>();
      if (u.rfind("data:", 0) == 0) {
        const size_t comma = u.find(',');
        if (comma == std::string::npos) fail(w + ".uri", "malformed data URI (no ',')");
        const std::string_view head(u.data() + 5, comma - 5);
        if (head.size() < 7 || head.substr(head.size() - 7) != ";base64") {
          fail(w + ".uri", "only base64 data URIs are supported");
        }
        storage_[i] = base64(u, comma + 1, w + ".uri");
        source = "its data URI";
      } else {
        if (has_scheme(u)) {
          fail(w + ".uri",
               "only relative file paths and data: URIs are supported, got \"" + u.substr(0, 40) + "\"");
        }
        const fs::path p = base_dir_ / fs::path(percent_decode(u));
        try {
          storage_[i] = read_file(p);
        } catch (const InputError& e) {
          fail(w + ".uri", e.what());
        }
        source = "'" + p.string() + "'";
      }
      data = storage_[i];
    }
    if (data.size() < length) {
      fail(w, "byteLength is " + std::to_string(length) + " but " + source + " holds only " +
                  std::to_string(data.size()) + " bytes");
    }
    buffers_[i] = data.substr(0, size_t(length));
    return *buffers_[i];
  }

  // accessors[i] as `type` ("SCALAR", "VEC2", "VEC3"), checked to fit its buffer view and buffer.
  Accessor accessor(size_t i, const char* type, Components allowed, const std::string& use) {
    const std::string w = idx("accessors", i);
    const Json& a = object_at("accessors", i);
    if (member(a, "sparse")) fail(w, "sparse accessors are not supported");
    Accessor acc;
    acc.component = uint(a, w, "componentType", std::nullopt);
    switch (acc.component) {
      case 5120:
      case 5121:
        acc.component_size = 1;
        break;
      case 5122:
      case 5123:
        acc.component_size = 2;
        break;
      case 5125:
      case 5126:
        acc.component_size = 4;
        break;
      default:
        fail(w + ".componentType",
             "expected 5120, 5121, 5122, 5123, 5125 or 5126, got " + std::to_string(acc.component));
    }
    if (allowed == kIndexTypes && acc.component != 5121 && acc.component != 5123 && acc.component != 5125) {
      fail(w + ".componentType", "expected 5121, 5123 or 5125 (unsigned byte, short or int) for the " + use +
                                     ", got " + std::to_string(acc.component));
    }
    const Json* t = member(a, "type");
    if (!t) fail(w, "the required key 'type' is missing");
    if (!t->is_string() || t->get_ref<const std::string&>() != type) {
      fail(w + ".type", std::string("expected \"") + type + "\" for the " + use + ", got " + describe(*t));
    }
    const size_t ncomp = type[0] == 'S' ? 1 : size_t(type[3] - '0');
    if (const Json* n = member(a, "normalized")) {
      if (!n->is_boolean()) fail(w + ".normalized", "expected true or false, got " + describe(*n));
      acc.normalized = n->get<bool>();
    }
    if (allowed == kIndexTypes && acc.normalized) fail(w + ".normalized", "indices cannot be normalized");
    const uint64_t count = uint(a, w, "count", std::nullopt);
    if (!member(a, "bufferView")) fail(w, "has no bufferView (accessors of zeros are not supported)");
    const size_t vi = index(a, w, "bufferView", "bufferViews");
    const std::string vw = idx("bufferViews", vi);
    const Json& view = object_at("bufferViews", vi);
    const size_t bi = index(view, vw, "buffer", "buffers");
    const uint64_t view_offset = uint(view, vw, "byteOffset", 0),
                   view_length = uint(view, vw, "byteLength", std::nullopt);
    const uint64_t element = ncomp * acc.component_size;
    uint64_t stride = uint(view, vw, "byteStride", 0);
    if (stride == 0) {
      stride = element;
    } else if (stride < element) {
      fail(vw + ".byteStride", std::to_string(stride) + " is smaller than the " + std::to_string(element) +
                                   "-byte elements of " + w);
    }
    const std::string_view buf = buffer(bi);
    if (sat_add(view_offset, view_length) > buf.size()) {
      fail(vw, "bytes " + std::to_string(view_offset) + " to " +
                   std::to_string(sat_add(view_offset, view_length)) + " lie outside buffers[" +
                   std::to_string(bi) + "] (" + std::to_string(buf.size()) + " bytes)");
    }
    const uint64_t offset = uint(a, w, "byteOffset", 0);
    if (count > 0) {
      const uint64_t need = sat_add(offset, sat_add(sat_mul(count - 1, stride), element));
      if (need > view_length) {
        fail(w, std::to_string(count) + " elements of " + std::to_string(element) + " bytes every " +
                    std::to_string(stride) + " from byteOffset " + std::to_string(offset) + " need " +
                    (need == kMax ? std::string("more bytes") : std::to_string(need) + " bytes") + " but " +
                    vw + " has " + std::to_string(view_length));
      }
    }
    acc.data = reinterpret_cast<const unsigned char*>(buf.data()) + view_offset + (count > 0 ? offset : 0);
    acc.count = size_t(count);
    acc.stride = size_t(stride);
    return acc;
  }

  glm::dmat4 local_transform(size_t i) const {
    const std::string w = idx("nodes", i);
    const Json& n = object_at("nodes", i);
    const std::vector<double> m = numbers(n, w, "matrix", 16);
    glm::dmat4 out(1.0);
    if (!m.empty()) {
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) out[c][r] = m[size_t(c * 4 + r)];  // column-major, as glTF stores it
      }
      return out;
    }
    std::vector<double> t = numbers(n, w, "translation", 3), q = numbers(n, w, "rotation", 4),
                        s = numbers(n, w, "scale", 3);
    if (t.empty()) t = {0, 0, 0};
    if (q.empty()) q = {0, 0, 0, 1};
    if (s.empty()) s = {1, 1, 1};
    const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(len > 0) || !std::isfinite(len)) fail(w + ".rotation", "is not a usable quaternion");
    const double x = q[0] / len, y = q[1] / len, z = q[2] / len, qw = q[3] / len;
    const glm::dmat3 r(1 - 2 * (y * y + z * z), 2 * (x * y + z * qw), 2 * (x * z - y * qw),   // column 0
                       2 * (x * y - z * qw), 1 - 2 * (x * x + z * z), 2 * (y * z + x * qw),   // column 1
                       2 * (x * z + y * qw), 2 * (y * z - x * qw), 1 - 2 * (x * x + y * y));  // column 2
    for (int c = 0; c < 3; ++c) out[c] = glm::dvec4(r[c] * s[size_t(c)], 0.0);
    out[3] = glm::dvec4(t[0], t[1], t[2], 1.0);
    return out;
  }

  // The meshes to add with their world transforms (see the file comment).
  std::vector<std::pair<size_t, glm::dmat4>> instances() const {
    std::vector<std::pair<size_t, glm::dmat4>> out;
    const Json& nodes = array("nodes");
    bool any_mesh_node = false;
    std::vector<char> is_child(nodes.size(), 0);
    for (size_t i = 0; i < nodes.size(); ++i) {
      const Json& n = object_at("nodes", i);
      if (member(n, "mesh")) any_mesh_node = true;
      if (const Json* c = member(n, "children")) {
        if (!c->is_array()) fail(idx("nodes", i) + ".children", "expected an array, got " + describe(*c));
        for (size_t k = 0; k < c->size(); ++k) {
          is_child[index_value((*c)[k], idx("nodes", i) + ".children[" + std::to_string(k) + "]", "nodes")] =
              1;
        }
      }
    }
    if (!any_mesh_node) {
      for (size_t m = 0; m < array("meshes").size(); ++m) out.emplace_back(m, glm::dmat4(1.0));
      return out;
    }
    std::vector<size_t> roots;
    const Json& scenes = array("scenes");
    std::string scene_name = "the node hierarchy";
    if (!scenes.empty() || member(doc_, "scene")) {
      const size_t s = member(doc_, "scene") ? index(doc_, "", "scene", "scenes") : 0;
      scene_name = idx("scenes", s);
      const Json& scene = object_at("scenes", s);
      if (const Json* list = member(scene, "nodes")) {
        if (!list->is_array()) fail(scene_name + ".nodes", "expected an array, got " + describe(*list));
        for (size_t k = 0; k < list->size(); ++k) {
          roots.push_back(index_value((*list)[k], scene_name + ".nodes[" + std::to_string(k) + "]", "nodes"));
        }
      }
    } else {
      for (size_t i = 0; i < nodes.size(); ++i) {
        if (!is_child[i]) roots.push_back(i);
      }
    }
    // Depth-first with an explicit stack (no recursion on hostile depths); each node once.
    std::vector<char> visited(nodes.size(), 0);
    std::vector<std::pair<size_t, glm::dmat4>> stack;
    for (size_t k = roots.size(); k-- > 0;) stack.emplace_back(roots[k], glm::dmat4(1.0));
    while (!stack.empty()) {
      const auto [i, parent] = stack.back();
      stack.pop_back();
      if (visited[i])
        fail(idx("nodes", i), "is reached twice in the node hierarchy (a cycle, or a node with two parents)");
      visited[i] = 1;
      const glm::dmat4 world = parent * local_transform(i);
      const Json& n = nodes[i];
      if (member(n, "mesh")) out.emplace_back(index(n, idx("nodes", i), "mesh", "meshes"), world);
      if (const Json* c = member(n, "children")) {
        for (size_t k = c->size(); k-- > 0;) stack.emplace_back(size_t(as_uint((*c)[k], "")), world);
      }
    }
    if (out.empty()) fail("", scene_name + " holds no mesh");
    return out;
  }

  void add_mesh(size_t mi, const glm::dmat4& world) {
    const std::string mw = idx("meshes", mi);
    const Json& mesh = object_at("meshes", mi);
    const Json* prims = member(mesh, "primitives");
    if (!prims) fail(mw, "the required key 'primitives' is missing");
    if (!prims->is_array()) fail(mw + ".primitives", "expected an array, got " + describe(*prims));
    const Placement place(world);
    for (size_t pi = 0; pi < prims->size(); ++pi) {
      add_primitive((*prims)[pi], mw + ".primitives[" + std::to_string(pi) + "]", place);
    }
  }

  // A mesh's world transform, with what maps its normals and whether it mirrors.
  struct Placement {
    glm::dmat4 world;
    double det;
    glm::dmat3 normal_matrix;
    explicit Placement(const glm::dmat4& w) : world(w) {
      const glm::dmat3 m3(world);
      det = glm::determinant(m3);
      // The cofactor matrix maps normals like the inverse transpose, up to a positive factor once
      // multiplied by the determinant's sign (normals are normalised later).
      normal_matrix =
          glm::dmat3(glm::cross(m3[1], m3[2]), glm::cross(m3[2], m3[0]), glm::cross(m3[0], m3[1]));
      if (det < 0) normal_matrix = -normal_matrix;
    }
  };

  // A primitive's triangles (modes 4 to 6 with a POSITION); other primitives are counted only.
  void add_primitive(const Json& prim, const std::string& pw, const Placement& place) {
    if (!prim.is_object()) fail(pw, "expected an object, got " + describe(prim));
    const uint64_t mode = uint(prim, pw, "mode", 4);
    if (mode > 6) fail(pw + ".mode", "expected 0 to 6, got " + std::to_string(mode));
    const Json* attrs = member(prim, "attributes");
    if (!attrs) fail(pw, "the required key 'attributes' is missing");
    if (!attrs->is_object()) fail(pw + ".attributes", "expected an object, got " + describe(*attrs));
    if (mode < 4 || !member(*attrs, "POSITION")) {
      ++other_primitives_;
      return;
    }
    ++triangle_primitives_;
    const std::string aw = pw + ".attributes";
    const Accessor pos =
        accessor(index(*attrs, aw, "POSITION", "accessors"), "VEC3", kAny, "POSITION of " + pw);
    const size_t n = pos.count;
    const std::optional<Accessor> nor = vertex_attribute(*attrs, pw, "NORMAL", "VEC3", n);
    const std::optional<Accessor> uv = vertex_attribute(*attrs, pw, "TEXCOORD_0", "VEC2", n);
    const size_t base = raw_.positions.size();
    if (n > std::numeric_limits<uint32_t>::max() - base)
      fail(pw, "the file has more vertices than pelt can index");

    const std::vector<uint32_t> corners = corner_list(prim, pw, n);
    const size_t nc = corners.size();
    if (mode == 4 && nc % 3 != 0) {
      fail(pw, std::to_string(nc) + " corners (TRIANGLES) is not a multiple of 3");
    }
    const size_t ntri = mode == 4 ? nc / 3 : (nc >= 3 ? nc - 2 : 0);
    // Instancing can multiply the data: check the totals against the memory ceiling.
    check_allocation(checked_mul(base + n, 2 * sizeof(Vec3) + sizeof(Vec2)), "the mesh's vertices");
    check_allocation(checked_mul(raw_.polygons.size() + ntri, sizeof(std::vector<uint32_t>) + 32),
                     "the mesh's triangles");
    add_vertices(place, pos, nor, uv);
    add_triangles(corners, mode, ntri, base, place.det < 0);
  }

  // An optional per-vertex attribute, which must have as many entries as POSITION.
  std::optional<Accessor> vertex_attribute(const Json& attrs, const std::string& pw, const char* key,
                                           const char* type, size_t n) {
    if (!member(attrs, key)) return std::nullopt;
    const std::string aw = pw + ".attributes";
    Accessor a = accessor(index(attrs, aw, key, "accessors"), type, kAny, std::string(key) + " of " + pw);
    if (a.count != n) {
      fail(aw + "." + key,
           "has " + std::to_string(a.count) + " entries but POSITION has " + std::to_string(n));
    }
    return a;
  }

  // Corner list: the indices (each below n), or consecutive vertices.
  std::vector<uint32_t> corner_list(const Json& prim, const std::string& pw, size_t n) {
    std::vector<uint32_t> corners;
    if (member(prim, "indices")) {
      const Accessor ia =
          accessor(index(prim, pw, "indices", "accessors"), "SCALAR", kIndexTypes, "indices of " + pw);
      corners.resize(ia.count);
      for (size_t k = 0; k < ia.count; ++k) {
        corners[k] = ia.index(k);
        if (corners[k] >= n) {
          fail(pw + ".indices", "entry " + std::to_string(k) + " is " + std::to_string(corners[k]) +
                                    ", out of range for the " + std::to_string(n) +
                                    " vertices of its POSITION");
        }
      }
    } else {
      corners.resize(n);
      for (size_t k = 0; k < n; ++k) corners[k] = uint32_t(k);
    }
    return corners;
  }

  void add_vertices(const Placement& place, const Accessor& pos, const std::optional<Accessor>& nor,
                    const std::optional<Accessor>& uv) {
    for (size_t k = 0; k < pos.count; ++k) {
      const glm::dvec4 p = place.world * glm::dvec4(pos.get(k, 0), pos.get(k, 1), pos.get(k, 2), 1.0);
      raw_.positions.emplace_back(to_float(p.x), to_float(p.y), to_float(p.z));
      if (nor) {
        const glm::dvec3 q = place.normal_matrix * glm::dvec3(nor->get(k, 0), nor->get(k, 1), nor->get(k, 2));
        raw_.normals.emplace_back(to_float(q.x), to_float(q.y), to_float(q.z));
      } else {
        raw_.normals.emplace_back(0.0f);  // falls back to the computed normal
      }
      raw_.uvs.push_back(uv ? Vec2(uv->get(k, 0), 1.0f - uv->get(k, 1)) : Vec2(0.0f));
    }
    any_normals_ |= nor.has_value();
    any_uvs_ |= uv.has_value();
  }

  // Triangles (mode 4), a strip (5) or a fan (6) of corners, offset by `base`.
  void add_triangles(const std::vector<uint32_t>& corners, uint64_t mode, size_t ntri, size_t base,
                     bool mirrored) {
    for (size_t t = 0; t < ntri; ++t) {
      uint32_t a, b, c;
      if (mode == 4) {
        a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
      } else if (mode == 5) {  // strip: every other triangle's winding is reversed
        a = corners[t], b = corners[t + 1], c = corners[t + 2];
        if (t % 2 == 1) std::swap(a, b);
      } else {  // fan
        a = corners[0], b = corners[t + 1], c = corners[t + 2];
      }
      if (mirrored) std::swap(b, c);  // a mirroring transform turns the winding around
      raw_.polygons.push_back({uint32_t(base + a), uint32_t(base + b), uint32_t(base + c)});
    }
  }

  const Json& doc_;
  const std::string& file_;
  fs::path base_dir_;
  std::optional<std::string_view> bin_;
  std::vector<std::string> storage_;  // sized once, so views into it stay valid
  std::vector<std::optional<std::string_view>> buffers_;
  RawMesh raw_;
  bool any_normals_ = false, any_uvs_ = false;
  size_t triangle_primitives_ = 0, other_primitives_ = 0;
};

// Splits a GLB container into its JSON text and its BIN chunk (if any).
std::string_view split_glb(const std::string& bytes, const std::string& file,
                           std::optional<std::string_view>& bin) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 12) throw InputError(file, "GLB file ends inside its 12-byte header");
  const uint32_t version = le_u32(b + 4), length = le_u32(b + 8);
  if (version != 2)
    throw InputError(file, "GLB version " + std::to_string(version) + " is not supported (expected 2)");
  if (length > bytes.size()) {
    throw InputError(file, "the GLB header gives a length of " + std::to_string(length) +
                               " bytes but the file has " + std::to_string(bytes.size()));
  }
  size_t pos = 12;
  std::string_view json;
  for (int chunk = 0; pos < length; ++chunk) {
    if (length - pos < 8)
      throw InputError(file, "GLB file ends inside the header of chunk " + std::to_string(chunk));
    const uint32_t clen = le_u32(b + pos), type = le_u32(b + pos + 4);
    pos += 8;
    if (clen > length - pos) {
      throw InputError(file, "GLB chunk " + std::to_string(chunk) + " says it holds " + std::to_string(clen) +
                                 " bytes but only " + std::to_string(length - pos) + " remain");
    }
    const std::string_view data(bytes.data() + pos, clen);
    if (chunk == 0) {
      if (type != 0x4E4F534Au) throw InputError(file, "the first GLB chunk is not JSON");
      json = data;
    } else if (type == 0x004E4942u && !bin) {
      bin = data;
    }  // other chunk types are ignored, as the specification asks
    pos += clen;
    pos = std::min<size_t>(length, (pos + 3) & ~size_t(3));  // chunks are padded to 4 bytes
  }
  if (json.empty()) throw InputError(file, "the GLB file has no JSON chunk");
  return json;
}

}  // namespace

Mesh parse_gltf(const std::string& bytes, const std::string& file, const fs::path& base_dir,
                const MeshOptions& options) {
  std::optional<std::string_view> bin;
  std::string text;
  if (bytes.rfind("glTF", 0) == 0) {
    std::string_view j = split_glb(bytes, file, bin);
    while (!j.empty() && (j.back() == '\0' || j.back() == ' ')) j.remove_suffix(1);
    text = std::string(j);
  } else {
    text = bytes;
  }
  Json doc;
  try {
    doc = parse_json(text, file);
  } catch (
      const Json::exception& e) {  // parse_json reports syntax errors; this is the rest (number overflow)
    const std::string msg = e.what();
    const size_t p = msg.find("] ");
    throw InputError(file, "invalid JSON: " + (p == std::string::npos ? msg : msg.substr(p + 2)));
  }
  if (!doc.is_object()) throw InputError(file, "expected a glTF JSON object, got " + describe(doc));
  const auto asset = doc.find("asset");
  if (asset == doc.end() || !asset->is_object())
    throw InputError(file, "no asset object (is this a glTF file?)");
  const auto version = asset->find("version");
  if (version == asset->end() || !version->is_string()) {
    throw InputError(file, "asset.version: expected a string such as \"2.0\"");
  }
  const std::string& v = version->get_ref<const std::string&>();
  if (v.rfind("2.", 0) != 0)
    throw InputError(file, "asset.version: glTF " + describe(*version) + " is not supported (expected 2.x)");
  if (const auto req = doc.find("extensionsRequired"); req != doc.end() && req->is_array()) {
    for (const Json& e : *req) {
      if (!e.is_string()) continue;
      const std::string& name = e.get_ref<const std::string&>();
      // Extensions that leave the geometry as core glTF stores it (materials, textures, lights)
      // or that pelt reads (KHR_mesh_quantization) are fine; others may hide the geometry.
      const bool ok = name == "KHR_mesh_quantization" || name.rfind("KHR_materials_", 0) == 0 ||
                      name.rfind("KHR_texture_", 0) == 0 || name.rfind("EXT_texture_", 0) == 0 ||
                      name == "KHR_lights_punctual";
      if (!ok)
        throw InputError(file, "the file requires the glTF extension " + name + ", which pelt does not read");
    }
  }
  Gltf g(doc, file, base_dir, bin);
  return finalize_mesh(g.read(), file, options);
}

}  // namespace pelt
