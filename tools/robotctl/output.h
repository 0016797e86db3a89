#pragma once
// What every robotctl subcommand shares: the global options, printing a reply (text or --json)
// with the exit status it means, and following a goal's "nav" events until it ends.
#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "daemon/client.h"

namespace robotctl {

inline constexpr int kRefused = 1;  // the daemon refused, or the goal failed
inline constexpr int kUsage = 2;
inline constexpr int kUnreachable = 3;  // no daemon answered

struct Options {
  std::string socket;
  bool json_output = false;
  double timeout_s = 5;
};

using ResultText = std::function<std::string(const nlohmann::json& result)>;

std::chrono::milliseconds Timeout(double seconds);
// Prints the reply's result (or error) and returns the exit status.
int Report(const nlohmann::json& reply, const Options& options, const ResultText& text);
// Reads events for at most `wait_s` seconds and hands each one of `stream` whose data carries
// `id_key` == `id` to `handle`, until it returns an exit status; nullopt when the time ran out.
std::optional<int> FollowEvents(
    robotd::Client& client, const std::string& stream, const std::string& id_key, uint64_t id, double wait_s,
    const std::function<std::optional<int>(const nlohmann::json& message)>& handle);
// Follows one goal's "nav" events until it ends or `wait_s` pass; prints each event, and the
// final result through `result_text` when given. 0 only when the goal succeeded.
int WaitForGoal(robotd::Client& client, uint64_t goal_id, const Options& options, double wait_s,
                const ResultText& result_text = {});

}  // namespace robotctl
