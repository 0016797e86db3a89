#include "drivers/ptu46/ptu46_pan_tilt.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/locked_copy.h"
#include "core/logging.h"
#include "core/options_check.h"
#include "core/units.h"
#include "drivers/ptu46/internal/ptu46_link.h"

namespace robotd::drivers {

using ptu46::Axis;
using ptu46::FormatCommand;
using ptu46::internal::Ptu46Link;

namespace {

double ArcsecToRadians(double arcsec) { return arcsec / 3600.0 * kDegree; }

std::string Degrees(double radians) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f deg", radians / kDegree);
  return text;
}

std::string SecondsText(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", seconds);
  return text;
}

}  // namespace

void Ptu46Options::Check() const {
  serial.Check();
  OptionsCheck("Ptu46Options")
      .InRange("reply_timeout", reply_timeout.count(), 0.01, 30)
      .InRange("timeout_retries", timeout_retries, 0, 10)
      .InRange("connect_timeout", connect_timeout.count(), 0.1, 120)
      .That(connect_timeout >= reply_timeout, "connect_timeout",
            "must be at least reply_timeout (" + SecondsText(reply_timeout.count()) + "), got " +
                SecondsText(connect_timeout.count()))
      .InRange("settings_timeout", settings_timeout.count(), 0.01, 120)
      .InRange("reset_timeout", reset_timeout.count(), 0.1, 300)
      .InRange("reconnect_period", reconnect_period.count(), 0.01, 60)
      .InRange("keepalive_period", keepalive_period.count(), 0.01, 60)
      .InRange("await_poll_period", await_poll_period.count(), 0.001, 1)
      .InRange("pan_speed_rad_s", pan_speed_rad_s, 0.1 * kDegree, 1000 * kDegree)
      .InRange("tilt_speed_rad_s", tilt_speed_rad_s, 0.1 * kDegree, 1000 * kDegree)
      .InRange("acceleration_rad_s2", acceleration_rad_s2, 0, 10000 * kDegree)
      .InRange("completion_time_factor", completion_time_factor, 1, 100)
      .InRange("completion_time_slack", completion_time_slack.count(), 0, 600);
}

Ptu46Options ReadPtu46Options(ConfigSection section) {
  Ptu46Options o;
  o.serial = ReadSerialPortOptions(section, 9600);
  o.reply_timeout = section.Duration("reply_timeout_s", o.reply_timeout, 0.01, 30);
  o.timeout_retries = static_cast<int>(section.Integer("timeout_retries", o.timeout_retries, 0, 10));
  o.connect_timeout = section.Duration("connect_timeout_s", o.connect_timeout, 0.1, 120);
  o.settings_timeout = section.Duration("settings_timeout_s", o.settings_timeout, 0.01, 120);
  o.reset_timeout = section.Duration("reset_timeout_s", o.reset_timeout, 0.1, 300);
  o.reconnect_period = section.Duration("reconnect_period_s", o.reconnect_period, 0.01, 60);
  o.keepalive_period = section.Duration("keepalive_period_s", o.keepalive_period, 0.01, 60);
  o.await_poll_period = section.Duration("await_poll_period_s", o.await_poll_period, 0.001, 1);
  o.pan_speed_rad_s = section.Number("pan_speed_deg_s", o.pan_speed_rad_s / kDegree, 0.1, 1000) * kDegree;
  o.tilt_speed_rad_s = section.Number("tilt_speed_deg_s", o.tilt_speed_rad_s / kDegree, 0.1, 1000) * kDegree;
  o.acceleration_rad_s2 = section.Number("acceleration_deg_s2", 0, 0, 10000) * kDegree;
  o.reset_if_uncalibrated = section.Bool("reset_if_uncalibrated", o.reset_if_uncalibrated);
  o.invert_pan = section.Bool("invert_pan", o.invert_pan);
  o.invert_tilt = section.Bool("invert_tilt", o.invert_tilt);
  o.completion_time_factor = section.Number("completion_time_factor", o.completion_time_factor, 1, 100);
  o.completion_time_slack = section.Duration("completion_time_slack_s", o.completion_time_slack, 0, 600);
  return CheckedOptions(section, o);
}

Ptu46PanTilt::Ptu46PanTilt(Ptu46Options options)
    : PanTilt("ptu46"), options_(std::move(options)),
      connection_("ptu", options_.reconnect_period, MakeSteadyClock(),
                  {[this] { ConnectLink(); }, [this] { link_.reset(); }}) {
  options_.Check();
}

Ptu46PanTilt::~Ptu46PanTilt() { Close(); }

void Ptu46PanTilt::Open() {
  if (!connection_.MarkOpen()) return;
  closing_ = false;
  first_attempt_ = true;
  supervisor_.Start([this] { Supervise(); });  // connects at once, off the caller's thread
}

void Ptu46PanTilt::Close() {
  if (!connection_.MarkClosed()) return;
  closing_ = true;  // a connect attempt, a reset or a caller's command waiting for its reply gives up
  supervisor_.Stop();
  std::lock_guard io(io_mutex_);
  closing_ = false;
  if (link_) {
    try {
      link_->Command(FormatCommand("h"), options_.reply_timeout);  // leave the unit at rest
    } catch (const DriverError&) {
      // Closing anyway.
    }
  }
  connection_.Disconnect();
}

// ---- connection ---------------------------------------------------------------------------

std::string Ptu46PanTilt::Command(Link& link, const std::string& command, Seconds timeout) {
  for (int attempt = 0;; ++attempt) {
    Seconds wait = timeout;
    if (connect_deadline_) {
      const Seconds left = std::chrono::duration_cast<Seconds>(*connect_deadline_ - Steady::now());
      if (left <= Seconds(0)) {
        throw DriverError("ptu46", "init sequence did not finish within connect_timeout " +
                                       SecondsText(options_.connect_timeout.count()));
      }
      wait = std::min(timeout, left);
    }
    try {
      return link.Command(command, wait);
    } catch (const ptu46::Ptu46LinkError& error) {
      if (attempt >= options_.timeout_retries) throw;
      // A dropped or garbled reply: every command we send is idempotent (absolute targets,
      // settings, queries), so sending it again is safe.
      Logger("ptu")->debug("{}; retrying", error.what());
      RecordError(error.what());
    }
  }
}

long Ptu46PanTilt::QueryInteger(Link& link, const std::string& query) {
  const std::string text = Command(link, FormatCommand(query), options_.reply_timeout);
  const auto value = ptu46::FirstInteger(text);
  if (!value) throw ptu46::Ptu46LinkError("reply to '" + query + "' is not a number: \"" + text + "\"");
  return *value;
}

Ptu46PanTilt::Positions Ptu46PanTilt::QueryPositions(Link& link) {
  Positions now;
  now.pan = QueryInteger(link, "pp");
  now.tilt = QueryInteger(link, "tp");
  std::lock_guard lock(state_mutex_);
  last_known_ = now;
  return now;
}

Ptu46UnitInfo Ptu46PanTilt::QueryUnit(Link& link) {
  Ptu46UnitInfo info;
  auto number = [&](const char* query) {
    const std::string text = Command(link, FormatCommand(query), options_.reply_timeout);
    const auto value = ptu46::FirstNumber(text);
    if (!value)
      throw ptu46::Ptu46LinkError(std::string("reply to '") + query + "' is not a number: \"" + text + "\"");
    return *value;
  };
  info.pan_resolution_arcsec = number("pr");
  info.tilt_resolution_arcsec = number("tr");
  info.pan_min = QueryInteger(link, "pn");
  info.pan_max = QueryInteger(link, "px");
  info.tilt_min = QueryInteger(link, "tn");
  info.tilt_max = QueryInteger(link, "tx");
  info.pan_speed_min = QueryInteger(link, "pl");
  info.pan_speed_max = QueryInteger(link, "pu");
  info.tilt_speed_min = QueryInteger(link, "tl");
  info.tilt_speed_max = QueryInteger(link, "tu");
  info.pan_acceleration = QueryInteger(link, "pa");
  info.tilt_acceleration = QueryInteger(link, "ta");
  return info;
}

namespace {
bool Calibrated(const Ptu46UnitInfo& info) {
  return info.pan_resolution_arcsec > 0 && info.tilt_resolution_arcsec > 0 && info.pan_min < info.pan_max &&
         info.tilt_min < info.tilt_max && info.pan_speed_max > 0 && info.tilt_speed_max > 0;
}
std::string Describe(const Ptu46UnitInfo& info) {
  return "PN..PX " + std::to_string(info.pan_min) + ".." + std::to_string(info.pan_max) + ", TN..TX " +
         std::to_string(info.tilt_min) + ".." + std::to_string(info.tilt_max);
}
}  // namespace

void Ptu46PanTilt::ResetUnit(Link& link) {
  resetting_ = true;
  struct Done {
    std::atomic<bool>& flag;
    ~Done() { flag = false; }
  } done{resetting_};
  Logger("ptu")->info("resetting the unit (axes run to their limits; up to {:.0f} s)",
                      options_.reset_timeout.count());
  // The reset reply "!T!T!P!P*" is made of limit tokens that, here, mean success.
  link.Command(FormatCommand("r"), options_.reset_timeout, /*limit_tokens_expected=*/true);
  // The reset has its own bound; the rest of a connect attempt gets connect_timeout again.
  if (connect_deadline_) connect_deadline_ = Steady::now() + ToSteadyDuration(options_.connect_timeout);
}

Ptu46UnitInfo Ptu46PanTilt::Initialize(Link& link) {
  // docs/hardware.md, PTU-46: the init sequence shared by the ROS and Player drivers.
  Command(link, FormatCommand("ft"), options_.reply_timeout);
  Command(link, FormatCommand("ed"), options_.reply_timeout);
  Command(link, FormatCommand("ci"), options_.reply_timeout);
  Command(link, FormatCommand("i"), options_.reply_timeout);
  Ptu46UnitInfo info = QueryUnit(link);
  if (!Calibrated(info)) {
    if (!options_.reset_if_uncalibrated) {
      throw DriverError("ptu46", "unit reports no usable limits (" + Describe(info) +
                                     "): not calibrated; reset it or set reset_if_uncalibrated");
    }
    ResetUnit(link);
    info = QueryUnit(link);
    if (!Calibrated(info))
      throw DriverError("ptu46",
                        "unit still reports no usable limits after a reset (" + Describe(info) + ")");
  }
  auto speed = [&](double rad_s, double arcsec, long low, long high, const char* axis) {
    const long wanted = std::lround(rad_s / ArcsecToRadians(arcsec));
    const long speed = std::clamp(wanted, low, high);
    if (speed != wanted) {
      Logger("ptu")->warn("{} speed {} pos/s is outside the unit's {}..{}; using {}", axis, wanted, low, high,
                          speed);
    }
    return speed;
  };
  info.pan_speed = speed(options_.pan_speed_rad_s, info.pan_resolution_arcsec, info.pan_speed_min,
                         info.pan_speed_max, "pan");
  info.tilt_speed = speed(options_.tilt_speed_rad_s, info.tilt_resolution_arcsec, info.tilt_speed_min,
                          info.tilt_speed_max, "tilt");
  Command(link, FormatCommand("ps", info.pan_speed), options_.reply_timeout);
  Command(link, FormatCommand("ts", info.tilt_speed), options_.reply_timeout);
  if (options_.acceleration_rad_s2 > 0) {
    info.pan_acceleration =
        std::max(1L, std::lround(options_.acceleration_rad_s2 / ArcsecToRadians(info.pan_resolution_arcsec)));
    info.tilt_acceleration = std::max(
        1L, std::lround(options_.acceleration_rad_s2 / ArcsecToRadians(info.tilt_resolution_arcsec)));
    Command(link, FormatCommand("pa", info.pan_acceleration), options_.settings_timeout);
    Command(link, FormatCommand("ta", info.tilt_acceleration), options_.settings_timeout);
  }
  info.firmware = Command(link, FormatCommand("v"), options_.reply_timeout);
  return info;
}

bool Ptu46PanTilt::TryConnect() {
  std::lock_guard io(io_mutex_);
  return connection_.TryConnect();
}

void Ptu46PanTilt::ConnectLink() {
  connect_deadline_ = Steady::now() + ToSteadyDuration(options_.connect_timeout);
  struct Done {
    std::optional<Steady::time_point>& deadline;
    ~Done() { deadline.reset(); }
  } done{connect_deadline_};
  auto link = std::make_unique<Link>(
      OpenSerialPort(options_.serial), [this](Axis axis) { OnLimitHit(axis); }, &closing_);
  const Ptu46UnitInfo info = Initialize(*link);
  const Positions now = QueryPositions(*link);
  link_ = std::move(link);
  std::lock_guard lock(state_mutex_);
  info_ = info;
  target_ = now;
  move_nominal_end_ = move_deadline_ = Steady::now();
  halted_ = limit_hit_in_move_ = false;
  last_io_ = Steady::now();
  Logger("ptu")->info("{} on {}: \"{}\"; {}, {:.4f}/{:.4f} arc-s per position, speed {}/{} pos/s",
                      connection_.ever_connected() ? "reconnected" : "connected", options_.serial.path,
                      info.firmware, Describe(info), info.pan_resolution_arcsec, info.tilt_resolution_arcsec,
                      info.pan_speed, info.tilt_speed);
}

void Ptu46PanTilt::DropLink(const std::string& reason) { connection_.Lost(reason); }

void Ptu46PanTilt::RecordError(const std::string& message) { connection_.RecordError(message); }

void Ptu46PanTilt::OnLimitHit(Axis axis) {
  // With limits enabled this only happens when the unit lost steps (manual p.8); positions are
  // then wrong until a reset.
  const std::string message = std::string(ptu46::AxisName(axis)) + " axis hit its limit (\"!" +
                              static_cast<char>(std::toupper(ptu46::AxisLetter(axis))) +
                              "\"): the unit lost steps and needs a reset";
  Logger("ptu")->warn("{}", message);
  RecordError(message);
  std::lock_guard lock(state_mutex_);
  limit_hit_in_move_ = true;
  limit_hit_axis_ = message;
}

template <typename Action>
auto Ptu46PanTilt::WithLink(const std::string& what, Action action) {
  if (resetting_) throw DriverError("ptu46", "busy: cannot " + what + " while the unit resets");
  std::unique_lock io(io_mutex_);
  if (!link_)
    throw DriverError("ptu46", "cannot " + what + ": not connected (" + connection_.OutageReason() + ")");
  try {
    auto result = action(*link_);
    std::lock_guard lock(state_mutex_);
    last_io_ = Steady::now();
    return result;
  } catch (const ptu46::Ptu46Error& error) {
    RecordError(error.what());
    throw;
  } catch (const DriverError& error) {
    DropLink(error.what());
    throw DriverError("ptu46", "cannot " + what + ": link lost (" + error.what() + ")");
  }
}

void Ptu46PanTilt::Supervise() {
  const bool connected = connection_.connected();
  if (!connected && std::exchange(first_attempt_, false)) {
    TryConnect();  // the first attempt at once: Open() has returned already
    return;
  }
  const Seconds period =
      connected ? std::min(options_.keepalive_period, options_.reconnect_period) : options_.reconnect_period;
  if (!supervisor_.WaitFor(period)) return;
  if (!connected) {
    TryConnect();
    return;
  }
  bool idle = false;
  {
    std::lock_guard lock(state_mutex_);
    idle = Steady::now() - last_io_ >= ToSteadyDuration(options_.keepalive_period);
  }
  if (!idle) return;
  std::unique_lock io(io_mutex_, std::try_to_lock);
  if (!io.owns_lock() || !link_) return;
  try {
    QueryPositions(*link_);  // also collects unsolicited limit tokens
    std::lock_guard state(state_mutex_);
    last_io_ = Steady::now();
  } catch (const ptu46::Ptu46Error& error) {
    RecordError(error.what());
  } catch (const DriverError& error) {
    DropLink(error.what());
  }
}

// ---- units and limits ---------------------------------------------------------------------

long Ptu46PanTilt::ToPositions(double angle_rad, Axis axis) const {
  const bool pan = axis == Axis::kPan;
  const double sign = (pan ? options_.invert_pan : options_.invert_tilt) ? -1.0 : 1.0;
  const double arcsec = pan ? info_->pan_resolution_arcsec : info_->tilt_resolution_arcsec;
  return std::lround(sign * angle_rad / ArcsecToRadians(arcsec));
}

double Ptu46PanTilt::ToRadians(long positions, Axis axis) const {
  const bool pan = axis == Axis::kPan;
  const double sign = (pan ? options_.invert_pan : options_.invert_tilt) ? -1.0 : 1.0;
  const double arcsec = pan ? info_->pan_resolution_arcsec : info_->tilt_resolution_arcsec;
  return sign * static_cast<double>(positions) * ArcsecToRadians(arcsec);
}

PanTiltLimits Ptu46PanTilt::Limits() const {
  std::lock_guard lock(state_mutex_);
  PanTiltLimits limits;
  if (!info_) return limits;
  // An inverted axis swaps which unit limit is the minimum.
  const double pan_a = ToRadians(info_->pan_min, Axis::kPan), pan_b = ToRadians(info_->pan_max, Axis::kPan);
  const double tilt_a = ToRadians(info_->tilt_min, Axis::kTilt),
               tilt_b = ToRadians(info_->tilt_max, Axis::kTilt);
  limits.pan_min_rad = std::min(pan_a, pan_b);
  limits.pan_max_rad = std::max(pan_a, pan_b);
  limits.tilt_min_rad = std::min(tilt_a, tilt_b);
  limits.tilt_max_rad = std::max(tilt_a, tilt_b);
  limits.pan_resolution_rad = ArcsecToRadians(info_->pan_resolution_arcsec);
  limits.tilt_resolution_rad = ArcsecToRadians(info_->tilt_resolution_arcsec);
  limits.max_pan_speed_rad_s = info_->pan_speed_max * limits.pan_resolution_rad;
  limits.max_tilt_speed_rad_s = info_->tilt_speed_max * limits.tilt_resolution_rad;
  return limits;
}

Ptu46PanTilt::Positions Ptu46PanTilt::CheckedTarget(PanTiltPose target) const {
  if (!connection_.connected()) {
    throw DriverError("ptu46", "cannot move: not connected (" + connection_.OutageReason() + ")");
  }
  std::lock_guard lock(state_mutex_);
  if (!info_) throw DriverError("ptu46", "cannot move: never connected");
  auto check = [&](double angle, Axis axis, long min, long max) {
    if (!std::isfinite(angle))
      throw ptu46::PanTiltLimitError(std::string(ptu46::AxisName(axis)) + " target is not a number");
    const long positions = ToPositions(angle, axis);
    const std::string name = ptu46::AxisName(axis);
    if (positions > max) {
      throw ptu46::PanTiltLimitError(name + " target " + std::to_string(positions) + " exceeds max " +
                                     std::to_string(max) + " (" + Degrees(angle) + " vs limit " +
                                     Degrees(ToRadians(max, axis)) + ")");
    }
    if (positions < min) {
      throw ptu46::PanTiltLimitError(name + " target " + std::to_string(positions) + " is below min " +
                                     std::to_string(min) + " (" + Degrees(angle) + " vs limit " +
                                     Degrees(ToRadians(min, axis)) + ")");
    }
    return positions;
  };
  return Positions{check(target.pan_rad, Axis::kPan, info_->pan_min, info_->pan_max),
                   check(target.tilt_rad, Axis::kTilt, info_->tilt_min, info_->tilt_max)};
}

Seconds Ptu46PanTilt::TrapezoidTime(long distance, long speed, long acceleration) const {
  const double d = std::abs(static_cast<double>(distance));
  const double v = std::max(1L, speed);
  if (acceleration <= 0) return Seconds(d / v);
  const double a = static_cast<double>(acceleration);
  // Triangle profile when the axis cannot reach full speed, else accelerate-cruise-decelerate.
  if (d < v * v / a) return Seconds(2 * std::sqrt(d / a));
  return Seconds(d / v + v / a);
}

void Ptu46PanTilt::StartMove(Link& link, Positions target) {
  Command(link, FormatCommand("pp", target.pan), options_.reply_timeout);
  Command(link, FormatCommand("tp", target.tilt), options_.reply_timeout);
  std::lock_guard lock(state_mutex_);
  auto time_from = [&](const Positions& from) {
    return std::max(TrapezoidTime(target.pan - from.pan, info_->pan_speed, info_->pan_acceleration),
                    TrapezoidTime(target.tilt - from.tilt, info_->tilt_speed, info_->tilt_acceleration));
  };
  // From where the unit last said it was, or from the previous target plus what was left of
  // that move (a move that replaces one still running may first have to finish its way).
  const auto now = Steady::now();
  const auto leftover = std::max(Steady::duration::zero(), move_nominal_end_ - now);
  const Seconds nominal =
      std::max(time_from(last_known_), time_from(target_) + std::chrono::duration_cast<Seconds>(leftover));
  move_nominal_end_ = now + ToSteadyDuration(nominal);
  move_deadline_ =
      now + ToSteadyDuration(nominal * options_.completion_time_factor + options_.completion_time_slack);
  target_ = target;
  halted_ = false;
  limit_hit_in_move_ = false;
}

// ---- commands -----------------------------------------------------------------------------

void Ptu46PanTilt::MoveTo(PanTiltPose target) {
  const Positions positions = CheckedTarget(target);
  WithLink("move", [&](Link& link) {
    StartMove(link, positions);
    return 0;
  });
}

void Ptu46PanTilt::MoveBy(PanTiltPose delta) {
  PanTiltPose target;
  {
    std::lock_guard lock(state_mutex_);
    if (!info_) throw DriverError("ptu46", "cannot move: never connected");
    target.pan_rad = ToRadians(target_.pan, Axis::kPan) + delta.pan_rad;
    target.tilt_rad = ToRadians(target_.tilt, Axis::kTilt) + delta.tilt_rad;
  }
  MoveTo(target);
}

bool Ptu46PanTilt::AwaitCompletion(Seconds timeout) {
  const auto caller_deadline = Steady::now() + ToSteadyDuration(timeout);
  std::optional<Positions> previous;
  while (true) {
    const Positions now = WithLink("await the move", [&](Link& link) { return QueryPositions(link); });
    Positions target;
    bool halted = false;
    Steady::time_point deadline;
    {
      std::lock_guard lock(state_mutex_);
      if (limit_hit_in_move_) throw DriverError("ptu46", limit_hit_axis_);
      target = target_;
      halted = halted_;
      deadline = move_deadline_;
    }
    if (now == target) return true;
    if (halted && previous && *previous == now) return true;  // a halted move ends where it stops
    previous = now;
    const auto time = Steady::now();
    if (!halted && time >= deadline) {
      const std::string message = "move did not finish within its expected time (pan at " +
                                  std::to_string(now.pan) + ", target " + std::to_string(target.pan) +
                                  "; tilt at " + std::to_string(now.tilt) + ", target " +
                                  std::to_string(target.tilt) + "): axis stalled?";
      RecordError(message);
      throw DriverError("ptu46", message);
    }
    if (time >= caller_deadline) return false;
    std::this_thread::sleep_for(
        std::min(ToSteadyDuration(options_.await_poll_period), caller_deadline - time));
  }
}

PanTiltPose Ptu46PanTilt::Position() {
  const Positions now = WithLink("read the position", [&](Link& link) { return QueryPositions(link); });
  std::lock_guard lock(state_mutex_);
  return PanTiltPose{ToRadians(now.pan, Axis::kPan), ToRadians(now.tilt, Axis::kTilt)};
}

void Ptu46PanTilt::Halt() {
  WithLink("halt", [&](Link& link) {
    Command(link, FormatCommand("h"), options_.reply_timeout);
    std::lock_guard lock(state_mutex_);
    halted_ = true;
    return 0;
  });
}

void Ptu46PanTilt::Reset() {
  std::unique_lock io(io_mutex_);
  if (!link_) throw DriverError("ptu46", "cannot reset: not connected (" + connection_.OutageReason() + ")");
  try {
    ResetUnit(*link_);
    const Ptu46UnitInfo info = Initialize(*link_);
    const Positions now = QueryPositions(*link_);
    std::lock_guard lock(state_mutex_);
    info_ = info;
    target_ = now;
    move_nominal_end_ = move_deadline_ = last_io_ = Steady::now();
    halted_ = limit_hit_in_move_ = false;
    connection_.ClearError();
  } catch (const ptu46::Ptu46Error& error) {
    RecordError(error.what());
    throw;
  } catch (const DriverError& error) {
    DropLink(error.what());
    throw DriverError("ptu46", std::string("reset failed: link lost (") + error.what() + ")");
  }
}

std::string Ptu46PanTilt::FirmwareVersion() const {
  std::lock_guard lock(state_mutex_);
  return info_ ? info_->firmware : "";
}

std::optional<Ptu46UnitInfo> Ptu46PanTilt::UnitInfo() const { return LockedCopy(state_mutex_, info_); }

DeviceHealth Ptu46PanTilt::Health() const { return connection_.Health(); }

}  // namespace robotd::drivers
