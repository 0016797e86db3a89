#pragma once
// Panorama acquisition (thesis ch. 3.1) as a sequence of short steps: move the pan-tilt unit to a
// shot's pan, wait for the move to complete and the unit to settle, take the first frame exposed
// after that, go on to the next shot. Each Step() returns within about `slice_s` (plus the time
// of one camera frame), so a caller (the daemon's navigator) checks cancellation and beats its
// heartbeat between steps; nothing here owns a thread. The move to the next shot starts as soon
// as a shot is taken, so the caller can process that shot (PanoramaBuilder::AddShot) while the
// unit moves.
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/frame.h"
#include "drivers/pan_tilt.h"
#include "navigation/frame_source.h"
#include "navigation/sweep_plan.h"

namespace robotd::navigation {

struct PanoramaAcquisitionOptions {
  SweepPlanOptions sweep;
  // Extra wait after the unit reports the move complete, for the ringing of the camera platform
  // to die out, seconds. 0.15: the simulated PTU's ringing time (drivers/sim, chosen); the
  // thesis gives none.
  double settle_time_s = 0.15;
  // Longest wait inside one Step(), seconds; keeps cancellation within 0.3 s (docs/DESIGN.md).
  double slice_s = 0.1;
  // A move that has not completed after this long fails the acquisition, seconds. 10: the
  // longest PTU-46 move (318 deg at its slowest speed) takes about 6 s.
  double move_timeout_s = 10;
  // A shot without a frame exposed after settling within this long fails, seconds. 1: 30 periods
  // of the DFW-VL500 at 30 Hz. Counted on the acquisition's clock and in real time, and both
  // must pass: a simulated clock faster than real time must not shorten the wait for a camera
  // that renders (or reads) its frames in real time on a loaded machine.
  double frame_timeout_s = 1;
  // Point the unit back at pan 0 / tilt 0 after the last shot (the move is started, not awaited).
  bool return_to_center = true;
  void Check() const;
};

// One shot: the image and where the unit pointed when it was exposed.
struct PanoramaShot {
  cv::Mat image;  // as the camera delivered it (BGR or grey)
  double commanded_pan_rad = 0;
  drivers::PanTiltPose ptu;  // reported at exposure (Frame::ptu_at_exposure, else Position())
  Seconds timestamp{0};      // exposure time
  uint64_t sequence = 0;     // camera frame sequence number
};

// Thrown when a shot cannot be taken: names the shot and the device's error.
class PanoramaAcquisitionError : public std::runtime_error {
 public:
  // "panorama shot 4 of 12 (pan -88.3 deg): <message>"
  PanoramaAcquisitionError(int shot, int shot_count, double pan_rad, const std::string& message);
  int shot() const { return shot_; }

 private:
  int shot_;
};

class PanoramaAcquisition {
 public:
  // Plans the sweep from the camera's focal length and width and the unit's limits. The unit and
  // the source must outlive this object; `clock` is the one the unit and the camera run on.
  PanoramaAcquisition(drivers::PanTilt& pan_tilt, FrameSource& frames, const Clock& clock,
                      double focal_length_px, int width_px, PanoramaAcquisitionOptions options = {});

  // Does one bounded piece of work. Returns true while more steps remain. Throws
  // PanoramaAcquisitionError (after halting the unit) when a move or a shot fails; later calls
  // then rethrow nothing and return false.
  bool Step();
  bool Done() const { return state_ == State::kDone || state_ == State::kFailed; }

  // The shot taken by the last Step(), once (for processing while the unit moves on).
  std::optional<PanoramaShot> TakeNewShot();

  const SweepPlan& plan() const { return plan_; }
  const std::vector<PanoramaShot>& shots() const { return shots_; }
  int shot_count() const { return static_cast<int>(plan_.pan_rad.size()); }
  int shots_taken() const { return static_cast<int>(shots_.size()); }
  // From the first Step() to the last shot's exposure, seconds of the clock.
  double elapsed_s() const { return elapsed_s_; }

 private:
  enum class State { kMove, kAwaitMove, kSettle, kCapture, kDone, kFailed };
  [[noreturn]] void Fail(const std::string& message);
  void StartMove();

  drivers::PanTilt& pan_tilt_;
  FrameSource& frames_;
  const Clock& clock_;
  PanoramaAcquisitionOptions options_;
  SweepPlan plan_;
  State state_ = State::kMove;
  size_t next_ = 0;                                           // shot being taken
  Seconds phase_start_{0};                                    // when the present wait began
  std::chrono::steady_clock::time_point capture_start_real_;  // when the wait for a frame began
  Seconds settled_at_{0};
  Seconds started_at_{-1};
  double elapsed_s_ = 0;
  std::vector<PanoramaShot> shots_;
  bool has_new_shot_ = false;
};

}  // namespace robotd::navigation
