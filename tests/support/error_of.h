#pragma once
// Small assertions' helpers shared by every test area.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace robotd::test_support {

// The message of the `Exception` that `action` throws; "(no error)" when it throws none (any other
// exception escapes and fails the test).
template <typename Exception = std::exception>
std::string ErrorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const Exception& e) {
    return e.what();
  }
  return "(no error)";
}

// The message with which `options.Check()` refuses them, e.g. "SweepPlanOptions.overlap_fraction:
// must be in [0, 0.9), got 1.2"; "(no error)" when it accepts them.
template <typename Options>
std::string CheckErrorOf(const Options& options) {
  return ErrorOf<std::invalid_argument>([&] { options.Check(); });
}

// True when `expected` appears in `calls` in this order (other calls may come between).
inline bool InOrder(const std::vector<std::string>& calls, const std::vector<std::string>& expected) {
  size_t next = 0;
  for (const std::string& call : calls) {
    if (next < expected.size() && call == expected[next]) ++next;
  }
  return next == expected.size();
}

}  // namespace robotd::test_support
