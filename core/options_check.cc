#include "core/options_check.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace robotd {

std::string FormatOptionNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void OptionsCheck::Fail(std::string_view field, const std::string& problem) const {
  throw std::invalid_argument(struct_name_ + "." + std::string(field) + ": " + problem);
}

const OptionsCheck& OptionsCheck::That(bool ok, std::string_view field, const std::string& problem) const {
  if (!ok) Fail(field, problem);
  return *this;
}

const OptionsCheck& OptionsCheck::InRange(std::string_view field, double value, double min,
                                          double max) const {
  // Written so that NaN fails too.
  if (!(value >= min && value <= max)) {
    Fail(field, "must be in [" + FormatOptionNumber(min) + ", " + FormatOptionNumber(max) + "], got " +
                    FormatOptionNumber(value));
  }
  return *this;
}

const OptionsCheck& OptionsCheck::AtLeast(std::string_view field, double value, double min) const {
  if (!(value >= min))
    Fail(field, "must be >= " + FormatOptionNumber(min) + ", got " + FormatOptionNumber(value));
  return *this;
}

const OptionsCheck& OptionsCheck::Positive(std::string_view field, double value) const {
  if (!(value > 0)) Fail(field, "must be > 0, got " + FormatOptionNumber(value));
  return *this;
}

const OptionsCheck& OptionsCheck::NotEmpty(std::string_view field, std::string_view value) const {
  if (value.empty()) Fail(field, "must not be empty");
  return *this;
}

}  // namespace robotd
