// The socket's line framing (daemon/line_framer.h): whatever the bytes and however they are split
// into reads, the framer yields the same lines, none longer than the cap or holding a newline,
// and holds at most the cap of an unfinished line.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "daemon/line_framer.h"

using robotd::LineFramer;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider input(data, size);
  const size_t cap = input.ConsumeIntegralInRange<size_t>(1, 64);
  std::vector<std::string> reads;
  while (input.remaining_bytes() > 0) {
    reads.push_back(input.ConsumeRandomLengthString(3 * cap));
  }
  LineFramer split(cap), whole(cap);
  std::vector<LineFramer::Line> by_read;
  std::string all;
  for (const std::string& read : reads) {
    for (LineFramer::Line& line : split.Feed(read)) by_read.push_back(std::move(line));
    if (split.pending() > cap) std::abort();
    all += read;
  }
  const std::vector<LineFramer::Line> at_once = whole.Feed(all);
  if (at_once.size() != by_read.size() || whole.pending() != split.pending()) std::abort();
  for (size_t i = 0; i < at_once.size(); ++i) {
    const LineFramer::Line& line = at_once[i];
    if (line.text != by_read[i].text || line.too_long != by_read[i].too_long) std::abort();
    if (line.text.size() > cap || line.text.find('\n') != std::string::npos) std::abort();
    if (line.too_long != line.text.empty()) std::abort();
  }
  return 0;
}
