#pragma once
// Name tables for enums: one table per enum, written beside the enum in the module that owns
// it, and read by everything that turns the enum into text or back (the scene parser, the
// command line's option checks and messages, the viewer's panel):
//
//   inline constexpr auto kTiltModeNames = name_table<TiltMode>({{TiltMode::Normal, "normal"}, ...});
//   kTiltModeNames.name(TiltMode::Away)   // "away"
//   kTiltModeNames.find("away")           // TiltMode::Away; std::nullopt for an unknown name

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pelt {

template <class E>
struct NameEntry {
  E value;
  std::string_view name;
};

template <class E, size_t N>
struct NameTable {
  std::array<NameEntry<E>, N> entries;

  // The value's name; a value missing from the table is a broken contract, answered with "?".
  constexpr std::string_view name(E value) const {
    for (const NameEntry<E>& e : entries)
      if (e.value == value) return e.name;
    return "?";
  }
  constexpr std::optional<E> find(std::string_view name) const {
    for (const NameEntry<E>& e : entries)
      if (e.name == name) return e.value;
    return std::nullopt;
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const NameEntry<E>& e : entries) out.emplace_back(e.name);
    return out;
  }
};

template <class E, size_t N>
constexpr NameTable<E, N> name_table(const NameEntry<E> (&entries)[N]) {
  NameTable<E, N> t{};
  for (size_t i = 0; i < N; ++i) t.entries[i] = entries[i];
  return t;
}

}  // namespace pelt
