#include "core/config_reader.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/toml_values.h"

namespace robotd {
namespace {

using toml_values::FormatNumber;
using toml_values::TypeName;

std::string ValueText(const toml::node& node) {
  std::ostringstream out;
  node.visit([&out](const auto& value) { out << value; });
  return out.str();
}

void FlattenInto(const toml::table& table, const std::string& prefix,
                 std::map<std::string, std::string>& out) {
  for (const auto& [key, node] : table) {
    const std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      FlattenInto(*sub, path, out);
    } else {
      out[path] = ValueText(node);
    }
  }
}

}  // namespace

ConfigDocument::ConfigDocument(toml::table table, std::string source_name)
    : table_(std::make_unique<toml::table>(std::move(table))),
      source_name_(std::move(source_name)),
      used_(std::make_unique<std::set<std::string>>()) {}

ConfigDocument ConfigDocument::Load(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string() + ": cannot open configuration file");
  std::ostringstream text;
  text << in.rdbuf();
  return Parse(text.str(), file.string());
}

ConfigDocument ConfigDocument::Parse(std::string_view text, std::string source_name) {
  try {
    return ConfigDocument(toml::parse(text, source_name), source_name);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw ConfigError(source_name + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                      ": TOML syntax error: " + std::string(error.description()));
  }
}

ConfigSection ConfigDocument::Root() { return ConfigSection(this, table_.get(), ""); }

std::string ConfigDocument::Where(const toml::node* node) const {
  if (node == nullptr || !node->source().begin) return source_name_;
  return source_name_ + ":" + std::to_string(node->source().begin.line) + ":" +
         std::to_string(node->source().begin.column);
}

void ConfigDocument::RejectUnknownKeys() const {
  // Depth-first so the first error reported is the first one a reader of the file meets.
  struct Walker {
    const ConfigDocument& doc;
    void Walk(const toml::table& table, const std::string& prefix) const {
      for (const auto& [key, node] : table) {
        const std::string path =
            prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
        if (!doc.used_->contains(path)) {
          std::string known;
          for (const auto& used : *doc.used_) {
            const bool in_table = prefix.empty() ? used.find('.') == std::string::npos
                                                 : used.rfind(prefix + ".", 0) == 0 &&
                                                       used.find('.', prefix.size() + 1) == std::string::npos;
            if (in_table)
              known += (known.empty() ? "" : ", ") + used.substr(prefix.empty() ? 0 : prefix.size() + 1);
          }
          throw ConfigError(doc.Where(&node) + ": " + path + ": unknown key" +
                            (known.empty() ? std::string() : " (known here: " + known + ")"));
        }
        if (const toml::table* sub = node.as_table()) Walk(*sub, path);
      }
    }
  };
  Walker{*this}.Walk(*table_, "");
}

std::map<std::string, std::string> ConfigDocument::Flatten() const {
  std::map<std::string, std::string> out;
  FlattenInto(*table_, "", out);
  return out;
}

ConfigSection::ConfigSection(ConfigDocument* doc, const toml::table* table, std::string path)
    : doc_(doc), table_(table), path_(std::move(path)) {}

std::string ConfigSection::KeyPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const std::string& ConfigSection::SourceName() const { return doc_->SourceName(); }

bool ConfigSection::Has(std::string_view key) const { return table_ != nullptr && table_->contains(key); }

const toml::node* ConfigSection::Find(std::string_view key) {
  doc_->MarkUsed(KeyPath(key));
  if (table_ == nullptr) return nullptr;
  return table_->get(key);
}

void ConfigSection::Fail(std::string_view key, const std::string& problem) const {
  const toml::node* node = table_ != nullptr ? table_->get(key) : nullptr;
  throw ConfigError(doc_->Where(node != nullptr ? node : table_) + ": " + KeyPath(key) + ": " + problem);
}

void ConfigSection::FailSection(const std::string& problem) const {
  throw ConfigError(doc_->Where(table_) + ": " + (path_.empty() ? std::string("(top level)") : path_) + ": " +
                    problem);
}

Seconds ConfigSection::Duration(std::string_view key, Seconds fallback, double min_s, double max_s) {
  return Seconds(Number(key, fallback.count(), min_s, max_s));
}

std::string ConfigSection::Choice(std::string_view key, std::string fallback,
                                  const std::vector<std::string>& allowed) {
  std::string value = String(key, std::move(fallback));
  for (const auto& option : allowed) {
    if (option == value) return value;
  }
  std::string list;
  for (const auto& option : allowed) list += (list.empty() ? "" : ", ") + ("\"" + option + "\"");
  Fail(key, "must be one of " + list + ", got \"" + value + "\"");
}

std::vector<double> ConfigSection::NumberArray(std::string_view key, std::vector<double> fallback) {
  const toml::node* node = Find(key);
  if (node == nullptr) return fallback;
  const toml::array* array = node->as_array();
  if (array == nullptr) Fail(key, "must be an array of numbers, got " + TypeName(*node));
  std::vector<double> values;
  for (const auto& element : *array) {
    if (auto integer = element.value_exact<int64_t>()) {
      values.push_back(static_cast<double>(*integer));
    } else if (auto real = element.value_exact<double>()) {
      values.push_back(*real);
    } else {
      Fail(key, "must be an array of numbers, has " + TypeName(element));
    }
  }
  return values;
}

std::vector<std::string> ConfigSection::StringArray(std::string_view key, std::vector<std::string> fallback) {
  const toml::node* node = Find(key);
  if (node == nullptr) return fallback;
  const toml::array* array = node->as_array();
  if (array == nullptr) Fail(key, "must be an array of strings, got " + TypeName(*node));
  std::vector<std::string> values;
  for (const auto& element : *array) {
    const auto* text = element.as_string();
    if (text == nullptr) Fail(key, "must be an array of strings, has " + TypeName(element));
    values.push_back(text->get());
  }
  return values;
}

ConfigSection ConfigSection::Section(std::string_view key) {
  const toml::node* node = Find(key);
  if (node == nullptr) return ConfigSection(doc_, nullptr, KeyPath(key));
  const toml::table* table = node->as_table();
  if (table == nullptr) Fail(key, "must be a table ([" + KeyPath(key) + "]), got " + TypeName(*node));
  return ConfigSection(doc_, table, KeyPath(key));
}

void ConfigSection::Ignore(std::string_view key) {
  // Marks the key and everything below it.
  doc_->MarkUsed(KeyPath(key));
  if (table_ == nullptr) return;
  if (const toml::table* sub = table_->get_as<toml::table>(key)) {
    std::map<std::string, std::string> leaves;
    FlattenInto(*sub, KeyPath(key), leaves);
    for (const auto& [path, value] : leaves) {
      for (size_t dot = path.find('.', KeyPath(key).size()); dot != std::string::npos;
           dot = path.find('.', dot + 1)) {
        doc_->MarkUsed(path.substr(0, dot));
      }
      doc_->MarkUsed(path);
    }
  }
}

}  // namespace robotd
