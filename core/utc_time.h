#pragma once
// UTC times as text, for file names and for reports.
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

namespace robotd {

// "20261220T224051Z": sorts by time and needs no quoting in a file name.
inline std::string UtcFileStamp(std::chrono::system_clock::time_point time = std::chrono::system_clock::now()) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(time);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &utc);
  return text;
}

// "2026-12-20T22:40:51.123Z" (ISO 8601 with milliseconds), for JSON.
inline std::string UtcIso8601(std::chrono::system_clock::time_point time) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(time.time_since_epoch()).count();
  const std::time_t seconds = static_cast<std::time_t>(ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[40];
  const size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", static_cast<int>(ms % 1000));
  return text;
}

}  // namespace robotd
