// PLY (the Stanford polygon format): ascii, binary_little_endian and binary_big_endian.
//
// Header lines: "ply", "format <ascii|binary_little_endian|binary_big_endian> <version>",
// "comment ..." and "obj_info ..." (ignored), "element <name> <count>", "property <type> <name>",
// "property list <count type> <item type> <name>", "end_header". Types: char/int8, uchar/uint8,
// short/int16, ushort/uint16, int/int32, uint/uint32, float/float32, double/float64.
//
// What is read:
//   element vertex: x y z (required); nx ny nz (normals); u v, s t, texture_u texture_v or
//     texture_s texture_t (texture coordinates); tx ty tz (per-vertex tilt directions: pelt's
//     way of giving strand directions in a mesh; vertex colours are never read as tilts);
//   element face: the list vertex_indices (or vertex_index), polygons fan-triangulated, vertex
//     indices counting from 0.
// Every other element and property, lists included, is skipped in all three formats. Messages
// count element entries from 1 ("vertex 1" is the first) and vertex indices from 0, as PLY does.
// Trailing bytes after the last element are ignored in binary files and refused in ascii ones
// (where they mean the header's counts are wrong).

#include <pelt/geometry/mesh.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/core/text.h>

#include "text_scan.h"

#include <bit>
#include <cstring>
#include <limits>
#include <optional>

namespace pelt {
namespace {

enum class Type : uint8_t { i8, u8, i16, u16, i32, u32, f32, f64 };
enum class Format { ascii, little, big };

std::optional<Type> parse_type(std::string_view s) {
  struct Name {
    const char* a;
    const char* b;
    Type t;
  };
  static constexpr Name kNames[] = {{"char", "int8", Type::i8},      {"uchar", "uint8", Type::u8},
                                    {"short", "int16", Type::i16},   {"ushort", "uint16", Type::u16},
                                    {"int", "int32", Type::i32},     {"uint", "uint32", Type::u32},
                                    {"float", "float32", Type::f32}, {"double", "float64", Type::f64}};
  for (const Name& n : kNames) {
    if (s == n.a || s == n.b) return n.t;
  }
  return std::nullopt;
}

constexpr size_t size_of(Type t) {
  switch (t) {
    case Type::i8:
    case Type::u8:
      return 1;
    case Type::i16:
    case Type::u16:
      return 2;
    case Type::i32:
    case Type::u32:
    case Type::f32:
      return 4;
    case Type::f64:
      return 8;
  }
  return 1;
}

constexpr bool is_integer(Type t) {
  return t != Type::f32 && t != Type::f64;
}

const char* type_name(Type t) {
  static constexpr const char* kNames[] = {"char", "uchar", "short", "ushort",
                                           "int",  "uint",  "float", "double"};
  return kNames[size_t(t)];
}

void integer_range(Type t, int64_t& lo, int64_t& hi) {
  // By Type: i8, u8, i16, u16, i32, then u32 (asked of no other type).
  static constexpr int64_t kRange[6][2] = {
      {-128, 127},
      {0, 255},
      {-32768, 32767},
      {0, 65535},
      {std::numeric_limits<int32_t>::min(), std::numeric_limits<int32_t>::max()},
      {0, std::numeric_limits<uint32_t>::max()}};
  const size_t i = std::min<size_t>(size_t(t), 5);
  lo = kRange[i][0], hi = kRange[i][1];
}

// Vertex attributes a property can fill.
enum Slot : int { kX, kY, kZ, kNx, kNy, kNz, kU, kV, kTx, kTy, kTz, kSlots };

struct Property {
  std::string name;
  Type type = Type::f32;  // the item type for lists
  bool list = false;
  Type count_type = Type::u8;
  int slot = -1;  // vertex attribute, or -1
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

struct Header {
  Format format = Format::ascii;
  std::vector<Element> elements;
  size_t data_begin = 0;  // byte offset of the first data byte
  size_t lines = 0;       // header lines (so ascii data starts on line lines + 1)
};

std::string show(std::string_view s) {
  return quote_bytes(s);
}

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) words.push_back(line.substr(b, i - b));
  }
  return words;
}

// Reads the header line by line; each keyword's line has its own stage. Messages name the line.
class HeaderParser {
 public:
  HeaderParser(const std::string& bytes, const std::string& file) : bytes_(bytes), file_(file) {}

  Header parse() {
    while (const std::optional<std::string_view> line = next_line()) {
      if (h_.lines == 1) {
        if (*line != "ply") fail("not a PLY file (the first line is " + show(*line) + ", expected 'ply')");
        continue;
      }
      if (!keyword_line(*line)) break;
    }
    if (!have_format_) throw InputError(file_, "the PLY header has no format line");
    h_.data_begin = pos_;
    return std::move(h_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(file_, "line " + std::to_string(h_.lines) + ": " + what);
  }

  // The next line without its line end; refuses a header that ends before end_header.
  std::optional<std::string_view> next_line() {
    const size_t nl = bytes_.find('\n', pos_);
    if (nl == std::string::npos) {
      if (h_.lines == 0) throw InputError(file_, "not a PLY file (no header)");
      throw InputError(file_, "the PLY header has no end_header line");
    }
    std::string_view line(bytes_.data() + pos_, nl - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = nl + 1;
    ++h_.lines;
    return line;
  }

  // One line after the first; false at end_header.
  bool keyword_line(std::string_view line) {
    const std::vector<std::string_view> w = split_words(line);
    if (w.empty()) return true;
    const std::string_view kw = w[0];
    if (kw == "comment" || kw == "obj_info") return true;
    if (kw == "end_header") {
      if (w.size() != 1) fail("unexpected text after end_header");
      return false;
    }
    if (kw == "format") {
      format_line(w);
    } else if (kw == "element") {
      element_line(w);
    } else if (kw == "property") {
      property_line(w);
    } else {
      fail("unknown header line " + show(line));
    }
    return true;
  }

  void format_line(const std::vector<std::string_view>& w) {
    if (have_format_) fail("a second format line");
    if (w.size() != 3) fail("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
    if (w[1] == "ascii") {
      h_.format = Format::ascii;
    } else if (w[1] == "binary_little_endian") {
      h_.format = Format::little;
    } else if (w[1] == "binary_big_endian") {
      h_.format = Format::big;
    } else {
      fail("unknown format " + show(w[1]) + " (expected ascii, binary_little_endian or binary_big_endian)");
    }
    have_format_ = true;
  }

  void element_line(const std::vector<std::string_view>& w) {
    if (w.size() != 3) fail("expected 'element <name> <count>'");
    Element e;
    e.name = std::string(w[1]);
    const auto [p, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
    if (ec != std::errc() || p != w[2].data() + w[2].size()) {
      fail("expected the count of element " + e.name + ", got " + show(w[2]));
    }
    if (e.name == "vertex" || e.name == "face") {
      for (const Element& o : h_.elements) {
        if (o.name == e.name) fail("a second element " + e.name);
      }
    }
    h_.elements.push_back(std::move(e));
  }

  void property_line(const std::vector<std::string_view>& w) {
    if (h_.elements.empty()) fail("a property before any element");
    Element& e = h_.elements.back();
    Property p;
    if (w.size() >= 2 && w[1] == "list") {
      if (w.size() != 5) fail("expected 'property list <count type> <item type> <name>'");
      const auto ct = parse_type(w[2]), it = parse_type(w[3]);
      if (!ct) fail("unknown property type " + show(w[2]));
      if (!it) fail("unknown property type " + show(w[3]));
      if (!is_integer(*ct))
        fail("the count type of list " + std::string(w[4]) + " must be an integer type, got " + show(w[2]));
      p.list = true, p.count_type = *ct, p.type = *it, p.name = std::string(w[4]);
    } else {
      if (w.size() != 3) fail("expected 'property <type> <name>'");
      const auto t = parse_type(w[1]);
      if (!t) fail("unknown property type " + show(w[1]));
      p.type = *t, p.name = std::string(w[2]);
    }
    for (const Property& o : e.props) {
      if (o.name == p.name) fail("element " + e.name + " has two properties named " + show(p.name));
    }
    e.props.push_back(std::move(p));
  }

  const std::string& bytes_;
  const std::string& file_;
  Header h_;
  size_t pos_ = 0;
  bool have_format_ = false;
};

Header parse_header(const std::string& bytes, const std::string& file) {
  return HeaderParser(bytes, file).parse();
}

float to_float(double d) {
  // A double beyond float's range becomes an infinity (which finalize_mesh reports), not UB.
  if (d > double(std::numeric_limits<float>::max())) return std::numeric_limits<float>::infinity();
  if (d < -double(std::numeric_limits<float>::max())) return -std::numeric_limits<float>::infinity();
  return float(d);
}

// Reads the values of the data section one by one, in either encoding, and words its errors with
// the element entry and property being read.
class DataReader {
 public:
  DataReader(const std::string& bytes, const Header& h, const std::string& file)
      : data_(std::string_view(bytes).substr(h.data_begin)),
        format_(h.format),
        swap_((h.format == Format::little) != (std::endian::native == std::endian::little)),
        header_lines_(h.lines),
        file_(file),
        scan_(data_, file) {}

  void at(const Element& e, uint64_t entry) { element_ = &e, entry_ = entry; }
  bool binary() const { return format_ != Format::ascii; }

  // A value of any type, as a double.
  double number(const Property& p, Type t) {
    if (binary()) {
      const unsigned char* b = take(size_of(t), p);
      switch (t) {
        case Type::i8:
          return double(int8_t(b[0]));
        case Type::u8:
          return double(b[0]);
        case Type::i16:
          return double(load<int16_t>(b));
        case Type::u16:
          return double(load<uint16_t>(b));
        case Type::i32:
          return double(load<int32_t>(b));
        case Type::u32:
          return double(load<uint32_t>(b));
        case Type::f32:
          return double(load<float>(b));
        case Type::f64:
          return load<double>(b);
      }
    }
    if (is_integer(t)) return double(ascii_integer(p, t));
    const std::string_view tok = next_token(p);
    double v = 0;
    if (!TextScan::parse_double(tok, v)) fail("expected a number, got " + show(tok), &p);
    return v;
  }

  // A value of an integer type.
  int64_t integer(const Property& p, Type t) {
    if (!binary()) return ascii_integer(p, t);
    const unsigned char* b = take(size_of(t), p);
    switch (t) {
      case Type::i8:
        return int8_t(b[0]);
      case Type::u8:
        return b[0];
      case Type::i16:
        return load<int16_t>(b);
      case Type::u16:
        return load<uint16_t>(b);
      case Type::i32:
        return load<int32_t>(b);
      case Type::u32:
        return load<uint32_t>(b);
      default:
        PELT_CHECK(false) << "integer() on a float type";
    }
    return 0;
  }

  // A list's length; refuses negative lengths and lengths the rest of the file cannot hold.
  uint64_t list_length(const Property& p) {
    const int64_t n = integer(p, p.count_type);
    if (n < 0) fail("list has a negative length (" + std::to_string(n) + ")", &p);
    const size_t rest = data_.size() - pos();
    // Each item takes size_of(type) bytes, or in ascii at least one character and a separator.
    const uint64_t fits = binary() ? rest / size_of(p.type) : (rest + 1) / 2;
    if (uint64_t(n) > fits) eof(&p);
    return uint64_t(n);
  }

  void skip(const Property& p) {
    if (p.list) {
      const uint64_t n = list_length(p);
      if (binary()) {
        pos_ += size_t(n) * size_of(p.type);  // list_length checked it fits
      } else {
        for (uint64_t i = 0; i < n; ++i) next_token(p);
      }
    } else if (binary()) {
      take(size_of(p.type), p);
    } else {
      next_token(p);
    }
  }

  // Binary only: skips `count` entries of `size` bytes each (an element of scalar properties).
  void skip_entries(const Element& e, uint64_t count, size_t size) {
    const size_t rest = data_.size() - pos_;
    if (size != 0 && count > rest / size) {
      at(e, rest / size);
      eof(nullptr);
    }
    pos_ += size_t(count) * size;
  }

  // Refuses non-whitespace after the last element in ascii files.
  void finish() {
    if (binary()) return;
    const std::string_view tok = scan_.token(false);
    if (!tok.empty()) {
      throw InputError(file_, "line " + std::to_string(line()) + ": more data after the last element (" +
                                  show(tok) + "); do the header's element counts match the data?");
    }
  }

  [[noreturn]] void fail(const std::string& what, const Property* p) const {
    std::string msg = binary() ? std::string() : "line " + std::to_string(line()) + ": ";
    msg += where();
    if (p) msg += ", property " + p->name;
    throw InputError(file_, msg + ": " + what);
  }

 private:
  std::string where() const {
    return "element " + element_->name + " " + std::to_string(entry_ + 1) + " of " +
           std::to_string(element_->count);
  }
  size_t line() const { return header_lines_ + scan_.line(); }
  size_t pos() const { return binary() ? pos_ : scan_.pos(); }

  [[noreturn]] void eof(const Property* p) const {
    std::string msg = "file ends inside " + where();
    if (p) msg += " (property " + p->name + ")";
    throw InputError(file_, msg);
  }

  const unsigned char* take(size_t n, const Property& p) {
    if (data_.size() - pos_ < n) eof(&p);
    const auto* b = reinterpret_cast<const unsigned char*>(data_.data() + pos_);
    pos_ += n;
    return b;
  }

  template <class T>
  T load(const unsigned char* b) const {
    unsigned char tmp[sizeof(T)];
    std::memcpy(tmp, b, sizeof(T));
    if (swap_) std::reverse(tmp, tmp + sizeof(T));
    T v;
    std::memcpy(&v, tmp, sizeof(T));
    return v;
  }

  std::string_view next_token(const Property& p) {
    const std::string_view tok = scan_.token(false);
    if (tok.empty()) eof(&p);
    return tok;
  }

  int64_t ascii_integer(const Property& p, Type t) {
    const std::string_view tok = next_token(p);
    int64_t v = 0;
    const char* b = tok.data();
    if (*b == '+') ++b;
    const auto [e, ec] = std::from_chars(b, tok.data() + tok.size(), v);
    if (ec != std::errc() || e != tok.data() + tok.size()) {
      fail("expected an integer (" + std::string(type_name(t)) + "), got " + show(tok), &p);
    }
    int64_t lo = 0, hi = 0;
    integer_range(t, lo, hi);
    if (v < lo || v > hi) fail(std::to_string(v) + " is out of range for " + type_name(t), &p);
    return v;
  }

  std::string_view data_;
  Format format_;
  bool swap_;
  size_t header_lines_;
  const std::string& file_;
  TextScan scan_;
  size_t pos_ = 0;  // binary position (ascii uses scan_)
  const Element* element_ = nullptr;
  uint64_t entry_ = 0;
};

// Assigns vertex attribute slots and checks that attribute groups are complete.
void assign_slots(Element& v, const std::string& file, bool& normals, bool& uvs, bool& tilts) {
  struct Alias {
    const char* name;
    int slot;
  };
  static constexpr Alias kAliases[] = {
      {"x", kX},         {"y", kY},         {"z", kZ},   {"nx", kNx}, {"ny", kNy},       {"nz", kNz},
      {"u", kU},         {"v", kV},         {"s", kU},   {"t", kV},   {"texture_u", kU}, {"texture_v", kV},
      {"texture_s", kU}, {"texture_t", kV}, {"tx", kTx}, {"ty", kTy}, {"tz", kTz}};
  static constexpr const char* kSlotNames[kSlots] = {"x", "y", "z",  "nx", "ny", "nz",
                                                     "u", "v", "tx", "ty", "tz"};
  const Property* by_slot[kSlots] = {};
  for (Property& p : v.props) {
    for (const Alias& a : kAliases) {
      if (p.name != a.name) continue;
      if (p.list)
        throw InputError(file, "element vertex: property " + p.name + " is a list, expected a number");
      if (by_slot[a.slot]) {
        throw InputError(file, "element vertex: properties " + by_slot[a.slot]->name + " and " + p.name +
                                   " give the same attribute");
      }
      p.slot = a.slot;
      by_slot[a.slot] = &p;
    }
  }
  auto group = [&](int first, int n, const char* what) {
    int present = 0;
    for (int s = first; s < first + n; ++s) present += by_slot[s] != nullptr;
    if (present == 0 || present == n) return present == n;
    for (int s = first; s < first + n; ++s) {
      if (!by_slot[s]) {
        throw InputError(file,
                         std::string("element vertex has no property ") + kSlotNames[s] + " (" + what + ")");
      }
    }
    return true;
  };
  if (!group(kX, 3, "positions need x, y and z")) {
    throw InputError(file, "element vertex has no property x (positions need x, y and z)");
  }
  normals = group(kNx, 3, "normals need nx, ny and nz");
  uvs = group(kU, 2, "texture coordinates need u and v");
  tilts = group(kTx, 3, "tilts need tx, ty and tz");
}

// The elements parse_ply reads: vertex (slots assigned) and face with its index list.
struct Layout {
  const Element* vertex = nullptr;
  const Element* face = nullptr;
  const Property* indices = nullptr;  // face's vertex_indices, when there is a face element
  bool normals = false, uvs = false, tilts = false;
};

Layout find_layout(Header& h, const std::string& file) {
  Layout l;
  Element* vertex = nullptr;
  for (Element& e : h.elements) {
    if (e.name == "vertex") vertex = &e;
    if (e.name == "face") l.face = &e;
  }
  if (!vertex) throw InputError(file, "the PLY header has no element vertex");
  assign_slots(*vertex, file, l.normals, l.uvs, l.tilts);
  l.vertex = vertex;
  if (vertex->count > std::numeric_limits<uint32_t>::max()) {
    throw InputError(
        file, "element vertex: " + std::to_string(vertex->count) + " vertices are more than pelt can index");
  }
  if (!l.face) return l;
  for (const Property& p : l.face->props) {
    if (p.name == "vertex_indices" || p.name == "vertex_index") {
      l.indices = &p;
      break;
    }
  }
  if (l.face->count > 0) {
    if (!l.indices) throw InputError(file, "element face has no property vertex_indices");
    if (!l.indices->list)
      throw InputError(file, "element face: property " + l.indices->name + " is not a list");
    if (!is_integer(l.indices->type)) {
      throw InputError(file, "element face: list " + l.indices->name + " must have an integer type, got " +
                                 type_name(l.indices->type));
    }
  }
  return l;
}

// Refuse counts the data cannot hold before allocating anything: in binary each entry takes at
// least its scalars' and list lengths' bytes, in ascii at least two characters per value. While
// all elements so far have a fixed size, the place where a short file ends is known exactly.
void check_counts_fit(const Header& h, size_t data_size, const std::string& file) {
  const bool ascii = h.format == Format::ascii;
  size_t before = 0;  // least bytes the elements before this one take
  bool exact = !ascii;
  for (const Element& e : h.elements) {
    size_t per_entry = 0;
    bool fixed = true;
    for (const Property& p : e.props) {
      per_entry += ascii ? 2 : size_of(p.list ? p.count_type : p.type);
      fixed &= !p.list;
    }
    const size_t left = data_size - std::min(before, data_size);
    const size_t need =
        checked_mul(size_t(std::min<uint64_t>(e.count, std::numeric_limits<size_t>::max())), per_entry);
    if (need > left + (ascii ? 1 : 0)) {
      if (exact && fixed) {
        const size_t entry = left / per_entry;
        size_t at = left % per_entry, k = 0;
        while (at >= size_of(e.props[k].type)) at -= size_of(e.props[k++].type);
        throw InputError(file, "file ends inside element " + e.name + " " + std::to_string(entry + 1) +
                                   " of " + std::to_string(e.count) + " (property " + e.props[k].name + ")");
      }
      throw InputError(
          file,
          "element " + e.name + ": " + std::to_string(e.count) + " entries need at least " +
              (need == std::numeric_limits<size_t>::max() ? std::string("more") : std::to_string(need)) +
              " bytes but only " + std::to_string(left) +
              " remain (is the file cut short, or the count wrong?)");
    }
    before += need;
    exact &= fixed;
  }
}

void read_vertices(DataReader& r, const Layout& l, RawMesh& raw) {
  const Element& e = *l.vertex;
  double val[kSlots] = {};
  for (uint64_t i = 0; i < e.count; ++i) {
    r.at(e, i);
    for (const Property& p : e.props) {
      if (p.slot >= 0) {
        val[p.slot] = r.number(p, p.type);
      } else {
        r.skip(p);
      }
    }
    raw.positions.emplace_back(to_float(val[kX]), to_float(val[kY]), to_float(val[kZ]));
    if (l.normals) raw.normals.emplace_back(to_float(val[kNx]), to_float(val[kNy]), to_float(val[kNz]));
    if (l.uvs) raw.uvs.emplace_back(to_float(val[kU]), to_float(val[kV]));
    if (l.tilts) raw.tilts.emplace_back(to_float(val[kTx]), to_float(val[kTy]), to_float(val[kTz]));
  }
}

void read_faces(DataReader& r, const Layout& l, RawMesh& raw) {
  const Element& e = *l.face;
  const size_t nv = size_t(l.vertex->count);
  for (uint64_t i = 0; i < e.count; ++i) {
    r.at(e, i);
    std::vector<uint32_t> poly;
    for (const Property& p : e.props) {
      if (&p != l.indices) {
        r.skip(p);
        continue;
      }
      const uint64_t n = r.list_length(p);
      poly.resize(size_t(n));
      for (uint64_t k = 0; k < n; ++k) {
        const int64_t idx = r.integer(p, p.type);
        if (idx < 0 || uint64_t(idx) >= nv) {
          r.fail("vertex index " + std::to_string(idx) + " is out of range (" + std::to_string(nv) +
                     " vertices, indices start at 0)",
                 nullptr);
        }
        poly[size_t(k)] = uint32_t(idx);
      }
    }
    raw.polygons.push_back(std::move(poly));
  }
}

// An element pelt does not read: skipped whole in binary when all its properties are scalars.
void skip_element(DataReader& r, const Element& e) {
  bool scalars = r.binary();
  size_t size = 0;
  for (const Property& p : e.props) scalars &= !p.list, size += size_of(p.type);
  if (scalars) {
    r.skip_entries(e, e.count, size);
    return;
  }
  for (uint64_t i = 0; i < e.count; ++i) {
    r.at(e, i);
    for (const Property& p : e.props) r.skip(p);
  }
}

}  // namespace

Mesh parse_ply(const std::string& bytes, const std::string& file, const MeshOptions& options) {
  Header h = parse_header(bytes, file);
  const Layout l = find_layout(h, file);
  check_counts_fit(h, bytes.size() - h.data_begin, file);

  const size_t nv = size_t(l.vertex->count);
  const size_t nf = l.face ? size_t(l.face->count) : 0;
  check_allocation(checked_mul(nv, 4 * sizeof(Vec3) + sizeof(Vec2)), "the mesh's vertices");
  check_allocation(checked_mul(nf, sizeof(std::vector<uint32_t>)), "the mesh's faces");
  RawMesh raw;
  raw.positions.reserve(nv);
  if (l.normals) raw.normals.reserve(nv);
  if (l.uvs) raw.uvs.reserve(nv);
  if (l.tilts) raw.tilts.reserve(nv);
  raw.polygons.reserve(nf);

  DataReader r(bytes, h, file);
  for (const Element& e : h.elements) {
    if (e.props.empty()) continue;  // takes no bytes, whatever its count
    if (&e == l.vertex) {
      read_vertices(r, l, raw);
    } else if (&e == l.face) {
      read_faces(r, l, raw);
    } else {
      skip_element(r, e);
    }
  }
  r.finish();
  return finalize_mesh(std::move(raw), file, options);
}

}  // namespace pelt
