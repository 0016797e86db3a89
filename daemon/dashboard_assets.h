#pragma once
// The dashboard's page: the files of daemon/dashboard/ (HTML, JavaScript, CSS, no build step),
// compiled into the daemon (cmake/embed_files.cmake), so an installed robotd serves them
// without a path to look them up and nothing is fetched from the internet at run time.
#include <cstddef>
#include <string_view>

namespace robotd {

struct DashboardAsset {
  std::string_view path;          // "/index.html"
  std::string_view content_type;  // "text/html; charset=utf-8"
  std::string_view bytes;
};

// Every file; `count` is set to their number.
const DashboardAsset* DashboardAssets(size_t& count);

}  // namespace robotd
