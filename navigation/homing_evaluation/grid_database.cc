#include "navigation/homing_evaluation/grid_database.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>

#include "core/atomic_file.h"

namespace robotd::navigation {

namespace {

std::string Trim(std::string_view text) {
  size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return std::string(text.substr(begin, end - begin));
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    fields.push_back(Trim(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool ParseDouble(const std::string& text, double* value) {
  const char* end = text.data() + text.size();
  auto [ptr, error] = std::from_chars(text.data(), end, *value);
  return error == std::errc() && ptr == end && std::isfinite(*value);
}

double NumberAt(const std::vector<std::string>& fields, size_t column, const std::filesystem::path& file,
                int line, std::string_view name) {
  double value = 0;
  if (column >= fields.size() || !ParseDouble(fields[column], &value)) {
    throw FileError(fmt::format("{}:{}: {}: not a number: \"{}\"", file.string(), line, name,
                                column < fields.size() ? fields[column] : ""));
  }
  return value;
}

}  // namespace

GridDatabase ReadBobImageDatabase(const std::filesystem::path& folder) {
  const std::filesystem::path entries_file = folder / "database_entries.csv";
  const std::filesystem::path metadata_file = folder / "database_metadata.yaml";
  GridDatabase database;
  database.name = folder.filename().string();
  if (database.name.empty()) database.name = folder.parent_path().filename().string();

  if (std::filesystem::exists(metadata_file)) {
    try {
      cv::FileStorage storage(metadata_file.string(), cv::FileStorage::READ);
      const cv::FileNode metadata = storage["metadata"];
      if (metadata.empty()) throw FileError(fmt::format("{}: no \"metadata\" node", metadata_file.string()));
      const cv::FileNode resolution = metadata["camera"]["resolution"];
      if (resolution.isSeq() && resolution.size() == 2) {
        database.resolution = {static_cast<int>(resolution[0]), static_cast<int>(resolution[1])};
      }
      if (!metadata["isRoute"].empty() && static_cast<int>(metadata["isRoute"]) != 0) {
        throw FileError(fmt::format("{}: a route database (isRoute), not a grid", metadata_file.string()));
      }
      if (!metadata["needsUnwrapping"].empty())
        database.needs_unwrapping = static_cast<int>(metadata["needsUnwrapping"]) != 0;
    } catch (const cv::Exception& error) {
      throw FileError(
          fmt::format("{}: not an OpenCV FileStorage file: {}", metadata_file.string(), error.what()));
    }
  }

  std::ifstream in(entries_file);
  if (!in) throw FileError(fmt::format("{}: cannot open", entries_file.string()));
  std::string line;
  if (!std::getline(in, line)) throw FileError(fmt::format("{}: empty file", entries_file.string()));
  std::map<std::string, size_t> columns;
  const std::vector<std::string> header = SplitCsv(line);
  for (size_t i = 0; i < header.size(); ++i) columns[header[i]] = i;
  auto column = [&](const std::string& name) {
    auto it = columns.find(name);
    if (it == columns.end())
      throw FileError(fmt::format("{}:1: no column \"{}\"", entries_file.string(), name));
    return it->second;
  };
  const size_t x_col = column("X [mm]"), y_col = column("Y [mm]"), heading_col = column("Heading [degrees]"),
               file_col = column("Filename");
  const auto gx = columns.find("Grid X"), gy = columns.find("Grid Y");
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (Trim(line).empty()) continue;
    const std::vector<std::string> fields = SplitCsv(line);
    GridPanorama panorama;
    panorama.position_m = {NumberAt(fields, x_col, entries_file, line_number, "X [mm]") / 1000,
                           NumberAt(fields, y_col, entries_file, line_number, "Y [mm]") / 1000};
    panorama.heading_rad =
        NumberAt(fields, heading_col, entries_file, line_number, "Heading [degrees]") * M_PI / 180;
    if (file_col >= fields.size() || fields[file_col].empty()) {
      throw FileError(fmt::format("{}:{}: no Filename", entries_file.string(), line_number));
    }
    panorama.image_file = folder / fields[file_col];
    if (gx != columns.end() && gy != columns.end() && gx->second < fields.size() &&
        gy->second < fields.size()) {
      panorama.label = fields[gx->second] + "," + fields[gy->second];
    } else {
      panorama.label = std::filesystem::path(fields[file_col]).stem().string();
    }
    database.panoramas.push_back(std::move(panorama));
  }
  if (database.panoramas.empty()) throw FileError(fmt::format("{}: no entries", entries_file.string()));
  return database;
}

GridDatabase ReadPanoramaCsv(const std::filesystem::path& csv_file) {
  std::ifstream in(csv_file);
  if (!in) throw FileError(fmt::format("{}: cannot open", csv_file.string()));
  GridDatabase database;
  database.name = csv_file.stem().string();
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<std::string> fields = SplitCsv(trimmed);
    double probe = 0;
    if (database.panoramas.empty() && fields.size() >= 2 && !ParseDouble(fields[1], &probe))
      continue;  // header
    if (fields.size() < 4) {
      throw FileError(
          fmt::format("{}:{}: expected file, x_m, y_m, heading_deg", csv_file.string(), line_number));
    }
    GridPanorama panorama;
    panorama.image_file = csv_file.parent_path() / fields[0];
    panorama.position_m = {NumberAt(fields, 1, csv_file, line_number, "x_m"),
                           NumberAt(fields, 2, csv_file, line_number, "y_m")};
    panorama.heading_rad = NumberAt(fields, 3, csv_file, line_number, "heading_deg") * M_PI / 180;
    panorama.label = std::filesystem::path(fields[0]).stem().string();
    database.panoramas.push_back(std::move(panorama));
  }
  if (database.panoramas.empty()) throw FileError(fmt::format("{}: no entries", csv_file.string()));
  return database;
}

}  // namespace robotd::navigation
