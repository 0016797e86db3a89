#include "daemon/process_usage.h"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

namespace robotd {

std::optional<ProcessUsage> ReadProcessUsage() {
  std::ifstream stat_file("/proc/self/stat");
  std::string stat;
  if (!std::getline(stat_file, stat)) return std::nullopt;
  // Fields after the command name (in parentheses, which may hold spaces): state is field 3,
  // utime and stime are fields 14 and 15 (proc(5)).
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int index = 3; index <= 15 && fields >> field; ++index) {
    if (index == 14) utime = std::stod(field);
    if (index == 15) stime = std::stod(field);
  }
  std::ifstream statm_file("/proc/self/statm");
  double size_pages = 0, resident_pages = 0;
  if (!(statm_file >> size_pages >> resident_pages)) return std::nullopt;
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  const double page = static_cast<double>(::sysconf(_SC_PAGESIZE));
  return ProcessUsage{(utime + stime) / ticks, resident_pages * page / (1024.0 * 1024.0)};
}

}  // namespace robotd
