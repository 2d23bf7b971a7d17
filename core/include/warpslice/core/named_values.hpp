#pragma once
// Name <-> value tables for the enums that users name in files and on command lines
// (interpolation, slab modes): one table beside each type, which the CLI, the scene reader and
// the Python module all read, so that a name is spelt, listed and refused in one place.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace warpslice {

template <class Enum>
struct NamedValue {
  const char* name;
  Enum value;
};

/// The value `name` names in `table`, or nothing.
template <class Enum, std::size_t N>
constexpr std::optional<Enum> value_named(const std::array<NamedValue<Enum>, N>& table, std::string_view name) {
  for (const NamedValue<Enum>& entry : table)
    if (name == entry.name) return entry.value;
  return std::nullopt;
}

/// The name `value` has in `table` ("?" for a value the table lacks).
template <class Enum, std::size_t N>
constexpr const char* name_of(const std::array<NamedValue<Enum>, N>& table, Enum value) {
  for (const NamedValue<Enum>& entry : table)
    if (entry.value == value) return entry.name;
  return "?";
}

/// The names, in the table's order (a command line's choices).
template <class Enum, std::size_t N>
std::vector<std::string> names_of(const std::array<NamedValue<Enum>, N>& table) {
  std::vector<std::string> names;
  for (const NamedValue<Enum>& entry : table) names.emplace_back(entry.name);
  return names;
}

/// "a, b or c", for messages.
template <class Enum, std::size_t N>
std::string name_list(const std::array<NamedValue<Enum>, N>& table) {
  std::string list;
  for (std::size_t k = 0; k < N; ++k) list += std::string(k == 0 ? "" : k + 1 == N ? " or " : ", ") + table[k].name;
  return list;
}

}  // namespace warpslice
