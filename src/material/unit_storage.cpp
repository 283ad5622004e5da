#include <pelt/material/unit_storage.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/io/atomic_file.h>
#include <pelt/io/image_io.h>
#include <pelt/io/json_reader.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>

namespace fs = std::filesystem;

namespace pelt {

namespace {

double round4(double x) {
  return std::round(x * 1e4) / 1e4;
}

std::string angle_text(double deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", round4(deg));
  return buf;
}

}  // namespace

MaterialUnit load_unit(const fs::path& where) {
  std::error_code ec;
  fs::path dir = where, json_path = where / "unit.json";
  if (!fs::exists(where, ec)) throw InputError(where.string(), "no such material unit folder");
  if (!fs::is_directory(where, ec)) {
    json_path = where;
    dir = where.has_parent_path() ? where.parent_path() : fs::path(".");
  }
  return parse_unit(read_file(json_path), json_path.string(), dir, read_image);
}

namespace {

// The top-level keys; returns the views' readers.
std::vector<JsonReader> read_unit_keys(JsonReader& r, const fs::path& dir, MaterialUnit& unit) {
  r.integer("version", 1, 1, 1);
  fs::path name_from = fs::absolute(dir).lexically_normal();
  if (name_from.filename().empty()) name_from = name_from.parent_path();
  unit.name = r.string("name", name_from.filename().string());
  unit.description = r.string("description", "");
  if (!r.has("kind")) r.fail("kind", "one of isotropic, anisotropic");
  unit.kind = r.choice("kind", "isotropic", {"isotropic", "anisotropic"}) == "isotropic"
                  ? UnitKind::Isotropic
                  : UnitKind::Anisotropic;
  if (!r.has("views")) r.fail("views", "an array of view objects");
  std::vector<JsonReader> views = r.object_array("views");
  if (views.empty()) r.fail("views", "an array of at least one view object");
  if (views.size() > kMaxUnitViews)
    r.fail("views", "an array of at most " + std::to_string(kMaxUnitViews) + " view objects");
  r.finish();
  return views;
}

// A view object's keys, before its image is read.
struct ViewEntry {
  UnitView view;
  fs::path image_path;
  bool has_aspect = false;
  double aspect = 1.0;
};

ViewEntry read_view_keys(JsonReader& v, const std::string& file, const fs::path& dir, bool aniso) {
  ViewEntry e;
  UnitView& uv = e.view;
  if (!v.is_string("image")) v.fail("image", "an image file name");
  e.image_path = v.file_path("image");
  uv.file = e.image_path.lexically_relative(dir).string();
  if (!v.has("theta_deg")) v.fail("theta_deg", "a number in [0, 180]");
  uv.theta = radians(float(v.number("theta_deg", 0.0, 0.0, 180.0)));
  if (aniso) {
    if (!v.has("phi_deg")) v.fail("phi_deg", "a number in [0, 360]");
    uv.phi = radians(float(v.number("phi_deg", 0.0, 0.0, 360.0)));
  } else if (v.has("phi_deg")) {
    throw InputError(file,
                     v.key_path("phi_deg") + ": only anisotropic units have phi_deg (kind is isotropic)");
  }
  const std::vector<double> root = v.numbers("root", {0.5, 0.0}, -1e30, 1e30, 2);
  if (root.size() != 2 || root[0] < 0 || root[0] > 1 || root[1] < 0 || root[1] > 1)
    v.fail("root", "an array of 2 numbers in [0, 1]");
  uv.root = Vec2(float(root[0]), float(root[1]));
  e.has_aspect = v.has("aspect");
  e.aspect = v.number("aspect", 1.0, 1e-3, 1e3);
  uv.source = v.string("source", "");
  const std::vector<double> crop = v.numbers("crop", {}, -1e30, 1e30, 4);
  if (!crop.empty()) {
    if (crop.size() != 4 || crop[2] < 1 || crop[3] < 1 || std::abs(crop[0]) > 1e6 ||
        std::abs(crop[1]) > 1e6 || crop[2] > 1e6 || crop[3] > 1e6)
      v.fail("crop", "[x, y, width, height] in pixels");
    for (double c : crop)
      if (c != std::floor(c)) v.fail("crop", "[x, y, width, height] in whole pixels");
    uv.crop = {int(crop[0]), int(crop[1]), int(crop[2]), int(crop[3])};
  }
  v.finish();
  return e;
}

// Refuses view i when an earlier view has its direction, named by key path.
void check_new_direction(const MaterialUnit& unit, const UnitView& uv, size_t i, const std::string& file,
                         bool aniso) {
  const Vec3 d = unit_direction(uv.theta, uv.phi);
  for (size_t j = 0; j < unit.views.size(); ++j) {
    const UnitView& o = unit.views[j];
    const bool same = aniso ? glm::length(d - unit_direction(o.theta, o.phi)) < 1e-5f
                            : std::abs(o.theta - uv.theta) < 1e-5f;
    if (same) {
      std::string what = "theta_deg " + angle_text(degrees(uv.theta));
      if (aniso) what += ", phi_deg " + angle_text(degrees(uv.phi));
      throw InputError(file, "views." + std::to_string(i) + ": duplicate view: same direction as views." +
                                 std::to_string(j) + " (" + what + ")");
    }
  }
}

// Reads view i's image (messages name the view and unit.json), counting its bytes against the
// memory ceiling, and makes it gray + alpha.
void read_view_image_into(ViewEntry& e, size_t i, const std::string& file, const UnitImageReader& read,
                          size_t& image_bytes) {
  UnitView& uv = e.view;
  try {
    uv.image = read(e.image_path);
    // The converted copy and the mipmaps take about as much again as the decoded images.
    image_bytes += uv.image.data().size() * sizeof(float);
    check_allocation(checked_mul(image_bytes, 2), "the unit's view images");
  } catch (const InputError& err) {
    throw InputError(err.file(),
                     err.detail() + " (image of views." + std::to_string(i) + " in " + file + ")");
  }
  if (uv.image.channels() == 1 || uv.image.channels() == 3) {
    throw InputError(e.image_path.string(),
                     "has no alpha channel; a unit image is gray + alpha or RGBA (image of views." +
                         std::to_string(i) + " in " + file + ")");
  }
  uv.image = uv.image.converted(2);
  uv.aspect = e.has_aspect ? float(e.aspect) : float(uv.image.width()) / float(uv.image.height());
}

}  // namespace

MaterialUnit parse_unit(const std::string& json_text, const std::string& file, const fs::path& dir,
                        const UnitImageReader& read_view_image) {
  const Json doc = parse_json(json_text, file);
  if (!doc.is_object()) throw InputError(file, "expected a JSON object, got " + describe_json(doc));
  JsonReader r(doc, file, "", dir);
  MaterialUnit unit;
  std::vector<JsonReader> views = read_unit_keys(r, dir, unit);
  const bool aniso = unit.kind == UnitKind::Anisotropic;
  size_t image_bytes = 0;  // all views' images, against the memory ceiling
  for (size_t i = 0; i < views.size(); ++i) {
    ViewEntry e = read_view_keys(views[i], file, dir, aniso);
    check_new_direction(unit, e.view, i, file, aniso);
    read_view_image_into(e, i, file, read_view_image, image_bytes);
    unit.views.push_back(std::move(e.view));
  }
  unit.finalize(file);
  return unit;
}

namespace {

std::string image_name(const MaterialUnit& unit, size_t i) {
  const UnitView& v = unit.views[i];
  char buf[64];
  if (unit.kind == UnitKind::Isotropic) {
    std::snprintf(buf, sizeof buf, "view%02zu_t%03d.png", i, int(std::lround(degrees(v.theta))));
  } else {
    std::snprintf(buf, sizeof buf, "view%02zu_t%03d_p%03d.png", i, int(std::lround(degrees(v.theta))),
                  int(std::lround(degrees(v.phi))));
  }
  return buf;
}

// Refuses to replace `dir` unless it is an empty folder or a unit folder holding no input;
// messages name it as `shown` (the path as the user gave it).
// Whether `dir` is a unit folder that would be replaced (true) or is missing or empty (false);
// throws when it must not be replaced.
bool check_replaceable(const fs::path& dir, const std::string& shown) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return false;
  if (!fs::is_directory(dir, ec))
    throw InputError(shown, "exists and is not a folder; refusing to replace it");
  const bool empty = fs::is_empty(dir, ec);
  if (!empty && !fs::exists(dir / "unit.json", ec)) {
    throw InputError(shown,
                     "exists and is not a material unit folder (no unit.json); refusing to replace it");
  }
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    try {
      refuse_if_input(e.path());
    } catch (const InputError&) {
      throw InputError(shown, "holds " + e.path().filename().string() +
                                  ", an input of this run; refusing to replace the folder");
    }
  }
  return !empty;
}

fs::path unit_dir(const fs::path& where) {
  fs::path dir = fs::absolute(where).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  return dir;
}

}  // namespace

bool check_unit_destination(const fs::path& where) {
  const fs::path dir = unit_dir(where);
  std::error_code ec;
  if (!fs::is_directory(dir.parent_path(), ec))
    throw InputError(where.string(), "its parent folder does not exist");
  return check_replaceable(dir, where.string());
}

void save_unit(const MaterialUnit& unit, const fs::path& where) {
  PELT_CHECK(!unit.views.empty());
  const fs::path dir = unit_dir(where);
  const fs::path parent = dir.parent_path();
  std::error_code ec;
  check_unit_destination(where);
  static std::atomic<unsigned> counter{0};
  const std::string tag = std::to_string(getpid()) + "-" + std::to_string(counter++);
  const std::string base = dir.filename().string();
  const fs::path temp = parent / (std::string(".").append(base).append(".tmp-").append(tag));
  fs::create_directory(temp, ec);
  if (ec) throw InputError(where.string(), "cannot create a temporary folder beside it: " + ec.message());
  try {
    Json doc = Json::object();
    doc["version"] = 1;
    doc["name"] = unit.name;
    if (!unit.description.empty()) doc["description"] = unit.description;
    doc["kind"] = unit_kind_name(unit.kind);
    Json views = Json::array();
    for (size_t i = 0; i < unit.views.size(); ++i) {
      const UnitView& v = unit.views[i];
      const std::string name = image_name(unit, i);
      write_png(temp / name, v.image.channels() == 2 ? v.image : v.image.converted(2));
      Json jv = Json::object();
      jv["image"] = name;
      jv["theta_deg"] = round4(degrees(v.theta));
      if (unit.kind == UnitKind::Anisotropic) jv["phi_deg"] = round4(degrees(v.phi));
      jv["root"] = {round4(v.root.x), round4(v.root.y)};
      jv["aspect"] = round4(v.aspect);
      if (!v.source.empty()) jv["source"] = v.source;
      if (v.crop.w > 0) jv["crop"] = {v.crop.x, v.crop.y, v.crop.w, v.crop.h};
      views.push_back(jv);
    }
    doc["views"] = views;
    write_file_atomic(temp / "unit.json", doc.dump(2) + "\n");
  } catch (...) {
    fs::remove_all(temp, ec);
    throw;
  }
  if (fs::exists(dir, ec)) {
    const fs::path old = parent / (std::string(".").append(base).append(".old-").append(tag));
    fs::rename(dir, old, ec);
    if (ec) {
      fs::remove_all(temp, ec);
      throw InputError(where.string(), "cannot replace the existing folder: " + ec.message());
    }
    fs::rename(temp, dir, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(old, dir, ec2);
      fs::remove_all(temp, ec2);
      throw InputError(where.string(), "cannot write: " + ec.message());
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(temp, dir, ec);
    if (ec) {
      std::error_code ec2;
      fs::remove_all(temp, ec2);
      throw InputError(where.string(), "cannot write: " + ec.message());
    }
  }
}

}  // namespace pelt
