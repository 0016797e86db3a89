#include "core/clock.h"

#include <stdexcept>
#include <thread>

namespace robotd {
namespace {

class ScaledClock final : public Clock {
 public:
  explicit ScaledClock(double scale) : scale_(scale), start_(std::chrono::steady_clock::now()) {
    if (!(scale > 0)) throw std::invalid_argument("clock time scale must be positive");
  }
  Seconds Now() const override {
    return std::chrono::duration_cast<Seconds>(std::chrono::steady_clock::now() - start_) * scale_;
  }
  void SleepFor(Seconds duration) const override {
    if (duration.count() > 0) std::this_thread::sleep_for(ToRealTime(duration));
  }
  Seconds ToRealTime(Seconds duration) const override { return duration / scale_; }

 private:
  double scale_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

std::shared_ptr<Clock> MakeSteadyClock() { return std::make_shared<ScaledClock>(1.0); }
std::shared_ptr<Clock> MakeScaledClock(double time_scale) { return std::make_shared<ScaledClock>(time_scale); }

}  // namespace robotd
