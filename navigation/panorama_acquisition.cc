#include "navigation/panorama_acquisition.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/logging.h"
#include "drivers/device_health.h"

namespace robotd::navigation {

namespace panorama_acquisition_cc {

constexpr double kDegreesPerRadian = 180 / M_PI;

void RequireAcquisitionOption(bool ok, const char* field, const char* range, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "PanoramaAcquisitionOptions." << field << ": must be " << range << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace panorama_acquisition_cc

using namespace panorama_acquisition_cc;

void PanoramaAcquisitionOptions::Check() const {
  sweep.Check();
  RequireAcquisitionOption(settle_time_s >= 0 && settle_time_s <= 10, "settle_time_s", "in [0, 10]",
                           settle_time_s);
  RequireAcquisitionOption(slice_s > 0 && slice_s <= 0.3, "slice_s", "in (0, 0.3]", slice_s);
  RequireAcquisitionOption(move_timeout_s > 0, "move_timeout_s", "positive", move_timeout_s);
  RequireAcquisitionOption(frame_timeout_s > 0, "frame_timeout_s", "positive", frame_timeout_s);
}

PanoramaAcquisitionError::PanoramaAcquisitionError(int shot, int shot_count, double pan_rad,
                                                   const std::string& message)
    : std::runtime_error([&] {
        char where[96];
        std::snprintf(where, sizeof where, "panorama shot %d of %d (pan %.1f deg): ", shot + 1, shot_count,
                      pan_rad * kDegreesPerRadian);
        return where + message;
      }()),
      shot_(shot) {}

PanoramaAcquisition::PanoramaAcquisition(drivers::PanTilt& pan_tilt, FrameSource& frames, const Clock& clock,
                                         double focal_length_px, int width_px,
                                         PanoramaAcquisitionOptions options)
    : pan_tilt_(pan_tilt), frames_(frames), clock_(clock), options_(options) {
  options_.Check();
  plan_ = PlanSweep(focal_length_px, width_px, pan_tilt_.Limits(), options_.sweep);
}

void PanoramaAcquisition::Fail(const std::string& message) {
  state_ = State::kFailed;
  try {
    pan_tilt_.Halt();
  } catch (const std::exception&) {
    // The unit is already failing; the original error is the one to report.
  }
  throw PanoramaAcquisitionError(static_cast<int>(next_), shot_count(), plan_.pan_rad[next_], message);
}

void PanoramaAcquisition::StartMove() {
  try {
    pan_tilt_.MoveTo({plan_.pan_rad[next_], plan_.tilt_rad});
  } catch (const std::exception& error) {
    Fail(std::string("move failed: ") + error.what());
  }
  phase_start_ = clock_.Now();
  state_ = State::kAwaitMove;
}

bool PanoramaAcquisition::Step() {
  switch (state_) {
    case State::kDone:
    case State::kFailed:
      return false;
    case State::kMove:
      started_at_ = clock_.Now();
      StartMove();
      return true;
    case State::kAwaitMove: {
      bool completed = false;
      try {
        completed = pan_tilt_.AwaitCompletion(Seconds(options_.slice_s));
      } catch (const std::exception& error) {
        Fail(std::string("waiting for the move failed: ") + error.what());
      }
      const Seconds now = clock_.Now();
      if (completed) {
        settled_at_ = now + Seconds(options_.settle_time_s);
        state_ = State::kSettle;
      } else if (now - phase_start_ > Seconds(options_.move_timeout_s)) {
        std::ostringstream message;
        message << "the pan-tilt unit did not complete the move within " << options_.move_timeout_s << " s";
        Fail(message.str());
      }
      return true;
    }
    case State::kSettle: {
      const Seconds remaining = settled_at_ - clock_.Now();
      if (remaining > Seconds(0)) clock_.SleepFor(std::min(remaining, Seconds(options_.slice_s)));
      if (clock_.Now() >= settled_at_) {
        state_ = State::kCapture;
        phase_start_ = clock_.Now();
        capture_start_real_ = std::chrono::steady_clock::now();
      }
      return true;
    }
    case State::kCapture: {
      std::optional<drivers::Frame> frame;
      try {
        frame = frames_.FrameExposedAfter(settled_at_, Seconds(options_.slice_s));
      } catch (const std::exception& error) {
        Fail(std::string("camera failed: ") + error.what());
      }
      if (!frame) {
        const Seconds timeout(options_.frame_timeout_s);
        if (clock_.Now() - phase_start_ > timeout &&
            std::chrono::steady_clock::now() - capture_start_real_ > timeout) {
          std::ostringstream message;
          message << "no camera frame within " << options_.frame_timeout_s << " s after the unit settled";
          Fail(message.str());
        }
        return true;
      }
      PanoramaShot shot;
      shot.image = std::move(frame->image);
      shot.commanded_pan_rad = plan_.pan_rad[next_];
      shot.timestamp = frame->timestamp;
      shot.sequence = frame->sequence;
      if (frame->ptu_at_exposure) {
        shot.ptu = *frame->ptu_at_exposure;
      } else {
        try {
          shot.ptu = pan_tilt_.Position();
        } catch (const std::exception& error) {
          Fail(std::string("reading the position failed: ") + error.what());
        }
      }
      shots_.push_back(std::move(shot));
      has_new_shot_ = true;
      elapsed_s_ = (shots_.back().timestamp - started_at_).count();
      ++next_;
      if (next_ < plan_.pan_rad.size()) {
        StartMove();
        return true;
      }
      state_ = State::kDone;
      if (options_.return_to_center) {
        try {
          pan_tilt_.MoveTo({0, 0});
        } catch (const std::exception& error) {
          Logger("navigation")
              ->warn("panorama: returning the pan-tilt unit to the centre failed: {}", error.what());
        }
      }
      return false;
    }
  }
  return false;
}

std::optional<PanoramaShot> PanoramaAcquisition::TakeNewShot() {
  if (!has_new_shot_) return std::nullopt;
  has_new_shot_ = false;
  return shots_.back();
}

}  // namespace robotd::navigation
