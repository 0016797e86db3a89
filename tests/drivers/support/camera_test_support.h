#pragma once
// Shared by the camera driver tests (IIDC, V4L2): grabbing while another thread reads status.
#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

#include "drivers/camera.h"

namespace robotd::drivers::fakes {

// Grabs `frames` frames (each within 0.5 s, else the list ends early) while another thread calls
// `read_status` in a loop, as `status` does: a race on the driver's state shows under TSan.
// Returns the frames' sequence numbers.
inline std::vector<uint64_t> GrabWhileReadingStatus(Camera& camera, int frames,
                                                    const std::function<void()>& read_status) {
  std::atomic<bool> done{false};
  std::thread reader([&] {
    while (!done) read_status();
  });
  std::vector<uint64_t> sequences;
  for (int i = 0; i < frames; ++i) {
    const auto frame = camera.Grab(Seconds(0.5));
    if (!frame) break;
    sequences.push_back(frame->sequence);
  }
  done = true;
  reader.join();
  return sequences;
}

}  // namespace robotd::drivers::fakes
