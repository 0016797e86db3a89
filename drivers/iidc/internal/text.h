#pragma once
// Message text shared by the IIDC driver's files.
#include <cstdio>
#include <string>
#include <vector>

namespace robotd::drivers::iidc_internal {

// "a, b, c" (or "none"), for errors that list what the camera offers.
template <typename T, typename Name>
inline std::string JoinNames(const std::vector<T>& items, Name name) {
  std::string text;
  for (const T& item : items) text += (text.empty() ? "" : ", ") + name(item);
  return text.empty() ? "none" : text;
}

inline std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace robotd::drivers::iidc_internal
