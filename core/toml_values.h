#pragma once
// The typed reads of one TOML value with their error texts ("must be an integer, got a string",
// "must be in [0, 10], got 12"), shared by the daemon's config reader (core/config_reader.h) and
// the world-file reader (drivers/sim): each caller only finds the node and says where an error is.
#include <toml++/toml.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>

namespace robotd::toml_values {

// Called with the problem ("must be a number, got a string"); it must throw (the caller adds the
// file, line and key).
using Fail = std::function<void(const std::string& problem)>;

std::string TypeName(const toml::node& node);  // "a string", "an integer", ...
std::string FormatNumber(double value);

// An integer or floating-point value, finite and in [min, max].
double Number(const toml::node& node, double min, double max, const Fail& fail);
int64_t Integer(const toml::node& node, int64_t min, int64_t max, const Fail& fail);
bool Bool(const toml::node& node, const Fail& fail);
std::string String(const toml::node& node, const Fail& fail);

// The typed getters of a view of one TOML table, written once for the config reader's
// ConfigSection and the world file's TomlFields. `Derived` supplies
//   const toml::node* Find(std::string_view key);  // null when absent; marks the key as read
//   [[noreturn]] void Fail(std::string_view key, const std::string& problem) const;
// (befriend TypedFields<Derived> when they are private). Each getter returns `fallback` for an
// absent key and fails, located at the key, for a wrong type or a value out of range.
template <typename Derived>
class TypedFields {
 public:
  double Number(std::string_view key, double fallback, double min, double max) {
    return Read(key, fallback, [&](const toml::node& node, const Fail& fail) {
      return toml_values::Number(node, min, max, fail);
    });
  }
  int64_t Integer(std::string_view key, int64_t fallback, int64_t min, int64_t max) {
    return Read(key, fallback, [&](const toml::node& node, const Fail& fail) {
      return toml_values::Integer(node, min, max, fail);
    });
  }
  bool Bool(std::string_view key, bool fallback) {
    return Read(key, fallback,
                [](const toml::node& node, const Fail& fail) { return toml_values::Bool(node, fail); });
  }
  std::string String(std::string_view key, std::string fallback) {
    return Read(key, std::move(fallback),
                [](const toml::node& node, const Fail& fail) { return toml_values::String(node, fail); });
  }

 private:
  template <typename T, typename Reader>
  T Read(std::string_view key, T fallback, const Reader& read) {
    Derived& self = static_cast<Derived&>(*this);
    const toml::node* node = self.Find(key);
    if (node == nullptr) return fallback;
    return read(*node, [&](const std::string& problem) { self.Fail(key, problem); });
  }
};

}  // namespace robotd::toml_values
