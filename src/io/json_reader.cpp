#include <pelt/io/json_reader.h>

#include <pelt/core/error.h>
#include <pelt/core/text.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace fs = std::filesystem;

namespace pelt {

Json parse_json(const std::string& text, const std::string& file) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line 3, column 5: ..."
    std::string msg = e.what();
    const auto p = msg.find("parse error");
    if (p != std::string::npos) msg = msg.substr(p);
    throw InputError(file, "invalid JSON: " + msg);
  } catch (const Json::exception& e) {
    // e.g. out_of_range for a number too large for a double (1e999).
    std::string msg = e.what();
    const auto p = msg.find("] ");
    if (p != std::string::npos) msg = msg.substr(p + 2);
    throw InputError(file, "invalid JSON: " + msg);
  }
}

void apply_override(Json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError("--set expects key.path=value, got '" + assignment + "'");
  }
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  Json value;
  try {
    value = Json::parse(text);
  } catch (const Json::parse_error&) {
    value = text;  // not JSON: a plain string such as a file name or an enum choice
  }
  Json* node = &doc;
  std::stringstream ss(key);
  std::string seg;
  std::vector<std::string> segs;
  while (std::getline(ss, seg, '.')) {
    if (seg.empty()) throw UsageError("--set: empty segment in key path '" + key + "'");
    segs.push_back(seg);
  }
  for (size_t i = 0; i < segs.size(); ++i) {
    const std::string& s = segs[i];
    const bool last = i + 1 == segs.size();
    if (node->is_array()) {
      size_t idx = 0;
      try {
        size_t used = 0;
        idx = std::stoul(s, &used);
        if (used != s.size()) throw std::invalid_argument(s);
      } catch (const std::exception&) {
        throw UsageError("--set " + key + ": '" + s + "' indexes an array and must be a number");
      }
      if (idx >= node->size())
        throw UsageError("--set " + key + ": index " + s + " is past the end of the array");
      node = &(*node)[idx];
    } else {
      if (node->is_null()) *node = Json::object();
      if (!node->is_object())
        throw UsageError("--set " + key + ": '" + s + "' is inside a value that is not an object");
      node = &(*node)[s];
    }
    if (last) *node = value;
  }
}

namespace {
// Whether `v` is small enough to show whole: at most `budget` values, nested at most 4 deep.
// Bounded, so a hostile document nested a million deep is never walked (dump() recurses).
bool small_json(const Json& v, int depth, int& budget) {
  if (--budget < 0 || depth > 4) return false;
  if (!v.is_structured()) return !v.is_string() || v.get_ref<const std::string&>().size() <= 40;
  if (v.size() > 16) return false;
  for (const Json& e : v) {
    if (!small_json(e, depth + 1, budget)) return false;
  }
  return true;
}
}  // namespace

std::string describe_json(const Json& v) {
  if (v.is_null()) return "null";
  int budget = 32;
  if (!small_json(v, 0, budget)) {
    if (v.is_object()) return "an object";
    if (v.is_array()) return "an array";
  }
  std::string s = v.is_string() && v.get_ref<const std::string&>().size() > 40
                      ? Json(v.get_ref<const std::string&>().substr(0, 40))
                            .dump(-1, ' ', false, Json::error_handler_t::replace)
                      : v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (v.is_object() && s.size() > 40) return "an object";
  if (v.is_array() && s.size() > 40) return "an array";
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

JsonReader::JsonReader(const Json& value, std::string file, std::string path, fs::path base_dir,
                       std::shared_ptr<const std::set<std::string>> overridden)
    : value_(value),
      file_(std::move(file)),
      path_(std::move(path)),
      base_dir_(std::move(base_dir)),
      overridden_(std::move(overridden)) {
  if (!value_.is_object() && !value_.is_null()) {
    throw InputError(file_, (path_.empty() ? std::string("the document") : path_) +
                                ": expected an object, got " + describe_json(value_));
  }
}

std::string JsonReader::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

std::string JsonReader::location(const std::string& key) const {
  std::string loc = key_path(key);
  if (overridden_ && overridden_->count(loc)) loc += " (from --set)";
  return loc;
}

bool JsonReader::has(const std::string& key) const {
  return value_.is_object() && value_.contains(key);
}

const Json* JsonReader::find(const std::string& key) {
  read_.insert(key);
  if (!value_.is_object()) return nullptr;
  auto it = value_.find(key);
  if (it == value_.end() || it->is_null()) return nullptr;
  return &*it;
}

void JsonReader::fail(const std::string& key, const std::string& expected) const {
  std::string got = "nothing";
  if (value_.is_object() && value_.contains(key)) got = describe_json(value_.at(key));
  throw InputError(file_, location(key) + ": expected " + expected + ", got " + got);
}

JsonReader JsonReader::object(const std::string& key) {
  static const Json kNull;
  const Json* v = find(key);
  if (v && !v->is_object()) fail(key, "an object");
  return JsonReader(v ? *v : kNull, file_, key_path(key), base_dir_, overridden_);
}

std::vector<JsonReader> JsonReader::object_array(const std::string& key) {
  std::vector<JsonReader> out;
  const Json* v = find(key);
  if (!v) return out;
  if (!v->is_array()) fail(key, "an array of objects");
  for (size_t i = 0; i < v->size(); ++i) {
    const Json& e = (*v)[i];
    const std::string p = key_path(key) + "." + std::to_string(i);
    if (!e.is_object()) throw InputError(file_, p + ": expected an object, got " + describe_json(e));
    out.emplace_back(e, file_, p, base_dir_, overridden_);
  }
  return out;
}

int64_t JsonReader::integer(const std::string& key, int64_t fallback, int64_t min, int64_t max) {
  const Json* v = find(key);
  if (!v) return fallback;
  auto expected = [&] {
    if (min == 1 && max >= (int64_t(1) << 31)) return std::string("a positive integer");
    if (min == 0 && max >= (int64_t(1) << 31)) return std::string("a non-negative integer");
    return "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  };
  int64_t i = 0;
  if (v->is_number_integer()) {
    if (v->is_number_unsigned() && v->get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
      fail(key, expected());
    i = v->get<int64_t>();
  } else if (v->is_number_float() && std::isfinite(v->get<double>()) &&
             v->get<double>() == std::floor(v->get<double>()) && std::abs(v->get<double>()) < 9e18) {
    i = int64_t(v->get<double>());
  } else {
    fail(key, expected());
  }
  if (i < min || i > max) fail(key, expected());
  return i;
}

double JsonReader::number(const std::string& key, double fallback, double min, double max) {
  const Json* v = find(key);
  if (!v) return fallback;
  auto expected = [&] {
    std::ostringstream os;
    if (max == std::numeric_limits<double>::infinity()) {
      if (min == 0)
        os << "a non-negative number";
      else
        os << "a number >= " << min;
    } else {
      os << "a number in [" << min << ", " << max << "]";
    }
    return os.str();
  };
  if (!v->is_number()) fail(key, expected());
  const double d = v->get<double>();
  if (!std::isfinite(d) || d < min || d > max) fail(key, expected());
  return d;
}

bool JsonReader::boolean(const std::string& key, bool fallback) {
  const Json* v = find(key);
  if (!v) return fallback;
  if (!v->is_boolean()) fail(key, "true or false");
  return v->get<bool>();
}

std::string JsonReader::string(const std::string& key, const std::string& fallback) {
  const Json* v = find(key);
  if (!v) return fallback;
  if (!v->is_string()) fail(key, "a string");
  return v->get<std::string>();
}

std::string JsonReader::choice(const std::string& key, const std::string& fallback,
                               std::initializer_list<const char*> choices) {
  return choice(key, fallback, std::vector<std::string>(choices.begin(), choices.end()));
}

std::string JsonReader::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& choices) {
  const Json* v = find(key);
  if (!v) return fallback;
  std::string list;
  for (const std::string& c : choices) list += (list.empty() ? "" : ", ") + c;
  if (!v->is_string()) fail(key, "one of " + list);
  const std::string s = v->get<std::string>();
  for (const std::string& c : choices) {
    if (s == c) return s;
  }
  fail(key, "one of " + list);
}

std::optional<Vec3> JsonReader::vec3(const std::string& key) {
  const Json* v = find(key);
  if (!v) return std::nullopt;
  if (!v->is_array() || v->size() != 3) fail(key, "an array of 3 numbers");
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const Json& e = (*v)[size_t(i)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) fail(key, "an array of 3 finite numbers");
    out[i] = e.get<float>();
  }
  return out;
}

std::optional<Vec3> JsonReader::direction(const std::string& key) {
  auto v = vec3(key);
  if (v && !(glm::length(*v) > 1e-8f)) fail(key, "a non-zero direction");
  if (v) *v = glm::normalize(*v);
  return v;
}

std::vector<double> JsonReader::numbers(const std::string& key, const std::vector<double>& fallback,
                                        double min, double max, size_t min_count) {
  const Json* v = find(key);
  if (!v) return fallback;
  std::ostringstream exp;
  exp << "an array of at least " << min_count << " number" << (min_count == 1 ? "" : "s") << " in [" << min
      << ", " << max << "]";
  if (!v->is_array() || v->size() < min_count) fail(key, exp.str());
  std::vector<double> out;
  for (const Json& e : *v) {
    if (!e.is_number()) fail(key, exp.str());
    const double d = e.get<double>();
    if (!std::isfinite(d) || d < min || d > max) fail(key, exp.str());
    out.push_back(d);
  }
  return out;
}

fs::path JsonReader::file_path(const std::string& key) {
  const Json* v = find(key);
  if (!v) return {};
  if (!v->is_string() || v->get<std::string>().empty()) fail(key, "a file path");
  fs::path p = v->get<std::string>();
  if (p.is_relative()) {
    const bool from_cli = overridden_ && overridden_->count(key_path(key));
    p = from_cli ? fs::current_path() / p : base_dir_ / p;
  }
  return p.lexically_normal();
}

void JsonReader::finish() const {
  if (!value_.is_object()) return;
  for (auto it = value_.begin(); it != value_.end(); ++it) {
    if (read_.count(it.key())) continue;
    // Every key this object knows has been asked for by now: the nearest is the likely meant one.
    const std::vector<std::string> known(read_.begin(), read_.end());
    std::string hint = did_you_mean(it.key(), known);
    if (hint.empty() && !known.empty() && known.size() <= 12) {
      hint = " (known keys: ";
      for (size_t i = 0; i < known.size(); ++i) hint += (i ? ", " : "") + known[i];
      hint += ")";
    }
    throw InputError(file_, printable(location(it.key())) + ": unknown key" + hint);
  }
}

}  // namespace pelt
