#include "core/toml_values.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace robotd::toml_values {
namespace {

[[noreturn]] void Raise(const Fail& fail, const std::string& problem) {
  fail(problem);
  throw std::logic_error("toml_values: the failure callback returned for: " + problem);
}

}  // namespace

std::string TypeName(const toml::node& node) {
  // clang-format off
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
  // clang-format on
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

double Number(const toml::node& node, double min, double max, const Fail& fail) {
  double value = 0;
  if (auto integer = node.value_exact<int64_t>()) {
    value = static_cast<double>(*integer);
  } else if (auto real = node.value_exact<double>()) {
    value = *real;
  } else {
    Raise(fail, "must be a number, got " + TypeName(node));
  }
  if (!std::isfinite(value) || value < min || value > max)
    Raise(fail,
          "must be in [" + FormatNumber(min) + ", " + FormatNumber(max) + "], got " + FormatNumber(value));
  return value;
}

int64_t Integer(const toml::node& node, int64_t min, int64_t max, const Fail& fail) {
  const auto value = node.value_exact<int64_t>();
  if (!value) Raise(fail, "must be an integer, got " + TypeName(node));
  if (*value < min || *value > max)
    Raise(fail, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                    std::to_string(*value));
  return *value;
}

bool Bool(const toml::node& node, const Fail& fail) {
  const auto value = node.value_exact<bool>();
  if (!value) Raise(fail, "must be true or false, got " + TypeName(node));
  return *value;
}

std::string String(const toml::node& node, const Fail& fail) {
  auto value = node.value_exact<std::string>();
  if (!value) Raise(fail, "must be a string, got " + TypeName(node));
  return std::move(*value);
}

}  // namespace robotd::toml_values
