#pragma once
// An error that carries a machine-readable code (`no_map`, `device_error`, ...) beside its
// message, for the layers that hand failures to clients: the protocol's CommandError, the
// navigator's GoalFailure.
#include <stdexcept>
#include <string>
#include <utility>

namespace robotd {

class CodedError : public std::runtime_error {
 public:
  CodedError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

}  // namespace robotd
