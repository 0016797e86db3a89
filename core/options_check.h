#pragma once
// What every options struct's `void Check() const` uses: each failed check throws
// std::invalid_argument naming the struct and the field, e.g.
// "SchedulerOptions.frame_budget_ms: must be in [0, 10000], got -1". The constructor (or the
// function) that takes the options calls Check(); so does the config reader (CheckedOptions in
// core/config_reader.h), which first checks each key itself so that its messages keep file:line:key.
#include <string>
#include <string_view>

namespace robotd {

class OptionsCheck {
 public:
  explicit OptionsCheck(std::string_view struct_name) : struct_name_(struct_name) {}

  const OptionsCheck& InRange(std::string_view field, double value, double min, double max) const;
  const OptionsCheck& AtLeast(std::string_view field, double value, double min) const;
  const OptionsCheck& Positive(std::string_view field, double value) const;  // > 0
  const OptionsCheck& NotEmpty(std::string_view field, std::string_view value) const;
  // The general case: `problem` says what is wrong ("must be even, got 641").
  const OptionsCheck& That(bool ok, std::string_view field, const std::string& problem) const;
  [[noreturn]] void Fail(std::string_view field, const std::string& problem) const;

 private:
  std::string struct_name_;
};

// The number as the config reader prints it ("0.1", "1e+06").
std::string FormatOptionNumber(double value);

}  // namespace robotd
