#include "drivers/sim/internal/toml_fields.h"

#include <cmath>
#include <sstream>

#include "core/config_reader.h"
#include "core/toml_values.h"

namespace robotd::drivers::sim::internal {
namespace {

std::optional<double> AsNumber(const toml::node& node) {
  if (auto integer = node.value_exact<int64_t>()) return static_cast<double>(*integer);
  if (auto real = node.value_exact<double>()) return *real;
  return std::nullopt;
}

}  // namespace

TomlFields::TomlFields(const toml::table* table, std::string path, std::shared_ptr<const std::string> source)
    : table_(table),
      path_(std::move(path)),
      source_(std::move(source)),
      used_(std::make_shared<std::set<std::string>>()) {}

std::string TomlFields::KeyPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string TomlFields::Where(const toml::node* node) const {
  if (node == nullptr || !node->source().begin) return *source_;
  return *source_ + ":" + std::to_string(node->source().begin.line) + ":" +
         std::to_string(node->source().begin.column);
}

void TomlFields::Fail(std::string_view key, const std::string& problem) const {
  const toml::node* node = table_->get(key);
  throw ConfigError(Where(node != nullptr ? node : table_) + ": " + KeyPath(key) + ": " + problem);
}

bool TomlFields::Has(std::string_view key) const { return table_->contains(key); }

const toml::node* TomlFields::Find(std::string_view key) {
  used_->insert(std::string(key));
  return table_->get(key);
}

double TomlFields::RequiredNumber(std::string_view key, double min, double max) {
  if (!Has(key)) Fail(key, "is required");
  return Number(key, 0, min, max);
}

std::string TomlFields::RequiredString(std::string_view key) {
  if (!Has(key)) Fail(key, "is required");
  return String(key, "");
}

std::vector<double> TomlFields::Numbers(std::string_view key, size_t count, double min, double max,
                                        std::vector<double> fallback) {
  const toml::node* node = Find(key);
  if (node == nullptr) return fallback;
  const toml::array* array = node->as_array();
  if (array == nullptr || array->size() != count)
    Fail(key, "must be an array of " + std::to_string(count) + " numbers");
  std::vector<double> values;
  for (const toml::node& element : *array) {
    const std::optional<double> value = AsNumber(element);
    if (!value) Fail(key, "must be an array of " + std::to_string(count) + " numbers");
    if (!std::isfinite(*value) || *value < min || *value > max) {
      Fail(key, "values must be in [" + toml_values::FormatNumber(min) + ", " +
                    toml_values::FormatNumber(max) + "], got " + toml_values::FormatNumber(*value));
    }
    values.push_back(*value);
  }
  return values;
}

cv::Point2d TomlFields::RequiredPoint(std::string_view key) {
  if (!Has(key)) Fail(key, "is required");
  const std::vector<double> xy = Numbers(key, 2, -1e4, 1e4, {});
  return {xy[0], xy[1]};
}

std::vector<cv::Point2d> TomlFields::RequiredPoints(std::string_view key, size_t min_count) {
  const toml::node* node = Find(key);
  if (node == nullptr) Fail(key, "is required");
  const toml::array* array = node->as_array();
  if (array == nullptr) Fail(key, "must be an array of [x, y] points");
  std::vector<cv::Point2d> points;
  for (const toml::node& element : *array) {
    const toml::array* pair = element.as_array();
    std::optional<double> x, y;
    if (pair != nullptr && pair->size() == 2) x = AsNumber(*pair->get(0)), y = AsNumber(*pair->get(1));
    if (!x || !y || !std::isfinite(*x) || !std::isfinite(*y) || std::abs(*x) > 1e4 || std::abs(*y) > 1e4) {
      throw ConfigError(Where(&element) + ": " + KeyPath(key) + ": point " + std::to_string(points.size()) +
                        " must be [x, y] in metres (|x|, |y| <= 1e4)");
    }
    points.emplace_back(*x, *y);
  }
  if (points.size() < min_count) Fail(key, "needs at least " + std::to_string(min_count) + " points");
  return points;
}

cv::Size2d TomlFields::SizeOrNumber(std::string_view key, cv::Size2d fallback, double min, double max) {
  if (!Has(key)) {
    Find(key);
    return fallback;
  }
  if (table_->get(key)->is_array()) {
    const std::vector<double> wh = Numbers(key, 2, min, max, {});
    return {wh[0], wh[1]};
  }
  const double side = Number(key, 0, min, max);
  return {side, side};
}

std::optional<TomlFields> TomlFields::Table(std::string_view key) {
  const toml::node* node = Find(key);
  if (node == nullptr) return std::nullopt;
  const toml::table* table = node->as_table();
  if (table == nullptr) Fail(key, "must be a table");
  return TomlFields(table, KeyPath(key), source_);
}

std::vector<TomlFields> TomlFields::Tables(std::string_view key) {
  const toml::node* node = Find(key);
  std::vector<TomlFields> tables;
  if (node == nullptr) return tables;
  const toml::array* array = node->as_array();
  if (array == nullptr) Fail(key, "must be an array of tables ([[" + std::string(key) + "]])");
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::table* table = array->get(i)->as_table();
    if (table == nullptr) Fail(key, "element " + std::to_string(i) + " must be a table");
    tables.emplace_back(table, KeyPath(key) + "[" + std::to_string(i) + "]", source_);
  }
  return tables;
}

std::vector<std::string> TomlFields::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [key, node] : *table_) keys.emplace_back(key.str());
  return keys;
}

void TomlFields::RejectUnknownKeys() const {
  for (const auto& [key, node] : *table_) {
    if (used_->contains(std::string(key.str()))) continue;
    std::string known;
    for (const std::string& name : *used_) known += (known.empty() ? "" : ", ") + name;
    throw ConfigError(Where(&node) + ": " + KeyPath(key.str()) + ": unknown key" +
                      (known.empty() ? std::string() : " (known here: " + known + ")"));
  }
}

}  // namespace robotd::drivers::sim::internal
