#pragma once
// Shared by the camera driver tests (IIDC, V4L2): grabbing while another thread reads status,
// waiting for a reconnecting camera's first frame.
#include <atomic>
#include <cstdint>
#include <functional>
#include <numeric>
#include <optional>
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

// The sequence numbers 1 .. count: what GrabWhileReadingStatus returns when no frame is lost.
inline std::vector<uint64_t> SequencesFromOne(int count) {
  std::vector<uint64_t> sequences(count);
  std::iota(sequences.begin(), sequences.end(), 1);
  return sequences;
}

// The first frame of up to `attempts` grabs of 0.5 s each (a camera that reconnects returns none
// until it is back); nullopt when none came.
inline std::optional<Frame> GrabFirstFrame(Camera& camera, int attempts) {
  std::optional<Frame> frame;
  for (int i = 0; i < attempts && !frame; ++i) frame = camera.Grab(Seconds(0.5));
  return frame;
}

}  // namespace robotd::drivers::fakes
