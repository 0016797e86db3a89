#pragma once
// The names of an enum's values (config keys, logs, error messages): one table per enum, looked
// up here, instead of a switch per enum.
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace robotd {

template <typename Enum>
using EnumName = std::pair<Enum, const char*>;

// The names are string literals, so the result may be kept as a std::string_view.
template <typename Enum, size_t N>
const char* NameIn(const EnumName<Enum> (&table)[N], Enum value, const char* unknown = "unknown") {
  for (const auto& [entry, name] : table) {
    if (entry == value) return name;
  }
  return unknown;
}

template <typename Enum, size_t N>
std::optional<Enum> ValueIn(const EnumName<Enum> (&table)[N], std::string_view name) {
  for (const auto& [entry, text] : table) {
    if (text == name) return entry;
  }
  return std::nullopt;
}

}  // namespace robotd
