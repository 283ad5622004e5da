#pragma once
// Validating reader for JSON description files (scenes, unit.json). A JsonReader wraps one JSON
// object together with the file it came from and its key path, and hands out typed values with
// defaults and range checks. Every error names the file and the full key path:
//   scene.json: sampling.count: expected a positive integer, got -3
// Keys that were never asked for are reported by finish() as unknown, so a typo never passes
// silently.

#include <pelt/core/math.h>
#include <pelt/core/names.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pelt {

using Json = nlohmann::json;

// Parses JSON text; throws InputError(file, "invalid JSON: ... at line L, column C").
Json parse_json(const std::string& text, const std::string& file);

// Applies `key.path=value` to a JSON document: the value is parsed as JSON when it is valid JSON,
// otherwise taken as a string. Intermediate objects are created; numeric segments index arrays.
// Throws UsageError on a malformed assignment.
void apply_override(Json& doc, const std::string& assignment);

class JsonReader {
 public:
  // `overridden` holds the key paths set from the command line (for messages and path resolution).
  JsonReader(const Json& value, std::string file, std::string path, std::filesystem::path base_dir,
             std::shared_ptr<const std::set<std::string>> overridden = nullptr);

  bool has(const std::string& key) const;
  bool is_string(const std::string& key) const { return has(key) && value_.at(key).is_string(); }
  bool is_number(const std::string& key) const { return has(key) && value_.at(key).is_number(); }
  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  // The full dotted key path of `key` inside this object.
  std::string key_path(const std::string& key) const;

  // A child object; when missing, an empty object (so defaults apply).
  JsonReader object(const std::string& key);
  // An array of objects.
  std::vector<JsonReader> object_array(const std::string& key);

  int64_t integer(const std::string& key, int64_t fallback, int64_t min, int64_t max);
  double number(const std::string& key, double fallback, double min, double max);
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  // One of `choices`; the message lists them.
  std::string choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<const char*> choices);
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& choices);
  // One of the names in an enum's table (core/names.h), as its value.
  template <class E, size_t N>
  E enumeration(const std::string& key, E fallback, const NameTable<E, N>& names) {
    return *names.find(choice(key, std::string(names.name(fallback)), names.names()));
  }
  std::optional<Vec3> vec3(const std::string& key);
  // A unit-length direction (normalised); zero vectors are refused.
  std::optional<Vec3> direction(const std::string& key);
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, double min,
                              double max, size_t min_count = 1);
  // A file path, resolved against the description file's folder (or the working folder when the
  // key was set on the command line). Empty when missing.
  std::filesystem::path file_path(const std::string& key);

  // Throws on the first key that was never read (an unknown key).
  void finish() const;

  // Throws InputError for `key` with "expected ..., got <value>".
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

 private:
  const Json* find(const std::string& key);
  std::string location(const std::string& key) const;
  const Json& value_;
  std::string file_, path_;
  std::filesystem::path base_dir_;
  std::shared_ptr<const std::set<std::string>> overridden_;
  std::set<std::string> read_;
};

// A short rendering of a JSON value for messages ("-3", "\"abc\"", "an object").
std::string describe_json(const Json& v);

}  // namespace pelt
