#pragma once
// Typed reads of one table of a world file that name the file, line, column and dotted key in
// every error ("multi_room.toml:40:10: walls[3].points: needs at least 2 points"), and reject
// keys nothing read. Internal to drivers/sim (the world-file loader).
#include <toml++/toml.h>

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/toml_values.h"

namespace robotd::drivers::sim::internal {

class TomlFields : public toml_values::TypedFields<TomlFields> {
 public:
  TomlFields(const toml::table* table, std::string path, std::shared_ptr<const std::string> source);

  bool Has(std::string_view key) const;
  // Number, Integer, Bool, String: toml_values::TypedFields.
  double RequiredNumber(std::string_view key, double min, double max);
  std::string RequiredString(std::string_view key);
  // [x, y]
  cv::Point2d RequiredPoint(std::string_view key);
  // [[x, y], [x, y], ...] with at least `min_count` points.
  std::vector<cv::Point2d> RequiredPoints(std::string_view key, size_t min_count);
  // An array of exactly `count` numbers, each in [min, max]; `fallback` when absent.
  std::vector<double> Numbers(std::string_view key, size_t count, double min, double max,
                              std::vector<double> fallback);
  // A number or a [w, h] pair (tile sizes); both in [min, max].
  cv::Size2d SizeOrNumber(std::string_view key, cv::Size2d fallback, double min, double max);
  // A sub-table (nullopt when absent).
  std::optional<TomlFields> Table(std::string_view key);
  // An array of tables ([[walls]] or [{...}, {...}]); empty when absent.
  std::vector<TomlFields> Tables(std::string_view key);
  // The keys of this table, in file order.
  std::vector<std::string> Keys() const;
  // Throws for the first key of this table that no read asked for.
  void RejectUnknownKeys() const;
  std::string KeyPath(std::string_view key) const;
  // The dotted path of this table, e.g. "walls[2]".
  const std::string& Path() const { return path_; }
  [[noreturn]] void Fail(std::string_view key, const std::string& problem) const;

 private:
  friend class toml_values::TypedFields<TomlFields>;
  const toml::node* Find(std::string_view key);
  std::string Where(const toml::node* node) const;
  const toml::table* table_;
  std::string path_;
  std::shared_ptr<const std::string> source_;
  std::shared_ptr<std::set<std::string>> used_;
};

}  // namespace robotd::drivers::sim::internal
