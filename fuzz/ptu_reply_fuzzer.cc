// The PTU-46 reply parser (drivers/ptu46/ptu46_protocol.h) on the unit's byte stream, split into
// reads anywhere: the same events whatever the split, numbers parsed without UB, and a stream
// without line ends (noise) does not grow the pending line without bound.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdlib>
#include <string>
#include <variant>
#include <vector>

#include "drivers/ptu46/ptu46_protocol.h"

using namespace robotd::drivers::ptu46;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider input(data, size);
  std::vector<std::string> reads;
  while (input.remaining_bytes() > 0) reads.push_back(input.ConsumeRandomLengthString(64));
  ReplyParser split, whole;
  std::vector<UnitEvent> by_read;
  std::string all;
  for (const std::string& read : reads) {
    for (UnitEvent& event : split.Feed(read)) by_read.push_back(std::move(event));
    if (split.PartialLineBytes() > kMaxLineBytes) std::abort();
    all += read;
  }
  const std::vector<UnitEvent> at_once = whole.Feed(all);
  if (at_once != by_read) std::abort();
  for (const UnitEvent& event : at_once) {
    if (const Reply* reply = std::get_if<Reply>(&event)) {
      (void)FirstNumber(reply->text);
      if (const auto value = FirstInteger(reply->text)) (void)FormatCommand("pp", *value);
      if (reply->text.size() > kMaxLineBytes) std::abort();
    }
  }
  (void)whole.CompleteBareAck();
  (void)ParseReplyLine(all);
  (void)FirstInteger(all);
  return 0;
}
