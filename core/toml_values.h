#pragma once
// The typed reads of one TOML value with their error texts ("must be an integer, got a string",
// "must be in [0, 10], got 12"), shared by the daemon's config reader (core/config_reader.h) and
// the world-file reader (drivers/sim): each caller only finds the node and says where an error is.
#include <toml++/toml.h>

#include <cstdint>
#include <functional>
#include <string>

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

}  // namespace robotd::toml_values
