#pragma once
// The one way a command-line tool reports a failure: the body's exceptions become
// "<tool>: <message>" on stderr and exit status 1, so every tool fails the same way.
#include <cstdio>
#include <exception>
#include <string_view>
#include <type_traits>

namespace robotd {

// Runs `body` (returning void, or an int exit status) and returns the tool's exit status: the
// body's own, 0 after a void body, 1 after an exception.
template <typename Body>
int RunTool(std::string_view tool, Body&& body) {
  try {
    if constexpr (std::is_void_v<std::invoke_result_t<Body&>>) {
      body();
      return 0;
    } else {
      return body();
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(tool.size()), tool.data(), error.what());
    return 1;
  }
}

}  // namespace robotd
