#pragma once
// Typed, validated access to a TOML configuration. Every read names its key, so every error can
// name the file, the line and the key: "robotd.toml:12:1: camera.rate_hz: must be in [1, 240],
// got 500". Keys that nothing read are reported as unknown (typos must not pass silently).
#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/clock.h"
#include "core/toml_values.h"

namespace robotd {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ConfigDocument;

// A view of one table of a ConfigDocument. Cheap to copy; the document must outlive it.
class ConfigSection : public toml_values::TypedFields<ConfigSection> {
 public:
  ConfigSection(ConfigDocument* doc, const toml::table* table, std::string path);

  bool Has(std::string_view key) const;
  // Number, Integer, Bool, String: toml_values::TypedFields.
  // A number of seconds (keys end in _s), range-checked like Number.
  Seconds Duration(std::string_view key, Seconds fallback, double min_s, double max_s);
  // A string that must be one of `allowed`.
  std::string Choice(std::string_view key, std::string fallback, const std::vector<std::string>& allowed);
  std::vector<double> NumberArray(std::string_view key, std::vector<double> fallback);
  std::vector<std::string> StringArray(std::string_view key, std::vector<std::string> fallback);
  // A sub-table; an empty section when absent, an error when the key holds something else.
  ConfigSection Section(std::string_view key);
  // Marks a key as known without reading it (e.g. the section of a driver that is not selected).
  void Ignore(std::string_view key);
  // The dotted name of a key in this section, e.g. "camera.rate_hz".
  std::string KeyPath(std::string_view key) const;
  // The file (or source name) the section was read from, to resolve paths relative to it.
  const std::string& SourceName() const;
  // Throws a ConfigError located at `key` (or at the section when the key is absent).
  [[noreturn]] void Fail(std::string_view key, const std::string& problem) const;
  // Throws a ConfigError located at the section itself ("file:line:col: camera: problem").
  [[noreturn]] void FailSection(const std::string& problem) const;

 private:
  friend class toml_values::TypedFields<ConfigSection>;
  const toml::node* Find(std::string_view key);
  ConfigDocument* doc_;
  const toml::table* table_;  // nullptr for an absent section
  std::string path_;
};

// Runs the options' own Check() (core/options_check.h) after a reader filled them in: a
// combination that no single key's range catches becomes a ConfigError at the section.
template <typename Options>
Options CheckedOptions(const ConfigSection& section, Options options) {
  try {
    options.Check();
  } catch (const std::invalid_argument& error) {
    section.FailSection(error.what());
  }
  return options;
}

class ConfigDocument {
 public:
  // Parses a file; a syntax error becomes a ConfigError naming the file, line and column.
  static ConfigDocument Load(const std::filesystem::path& file);
  static ConfigDocument Parse(std::string_view text, std::string source_name);

  ConfigDocument(ConfigDocument&&) noexcept = default;
  ConfigDocument& operator=(ConfigDocument&&) noexcept = default;

  ConfigSection Root();
  const std::string& SourceName() const { return source_name_; }
  // Throws for the first key that no reader asked for, listing the known keys of its table.
  void RejectUnknownKeys() const;
  // Every leaf as "dotted.key" -> value text, to tell which keys changed between two loads.
  std::map<std::string, std::string> Flatten() const;

 private:
  friend class ConfigSection;
  ConfigDocument(toml::table table, std::string source_name);
  std::string Where(const toml::node* node) const;
  void MarkUsed(const std::string& dotted_key) { used_->insert(dotted_key); }

  std::unique_ptr<toml::table> table_;
  std::string source_name_;
  std::unique_ptr<std::set<std::string>> used_;
};

}  // namespace robotd
