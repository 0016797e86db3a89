#pragma once
// Small assertions' helpers shared by every test area.
#include <functional>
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

// True when `expected` appears in `calls` in this order (other calls may come between).
inline bool InOrder(const std::vector<std::string>& calls, const std::vector<std::string>& expected) {
  size_t next = 0;
  for (const std::string& call : calls) {
    if (next < expected.size() && call == expected[next]) ++next;
  }
  return next == expected.size();
}

}  // namespace robotd::test_support
