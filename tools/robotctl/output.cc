#include "tools/robotctl/output.h"

#include <iostream>

#include "tools/robotctl/status_text.h"

namespace robotctl {

using nlohmann::json;

std::chrono::milliseconds Timeout(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(seconds * 1000));
}

int Report(const json& reply, const Options& options, const ResultText& text) {
  if (options.json_output) {
    std::cout << reply.dump() << "\n";
  } else if (reply.value("ok", false)) {
    const std::string rendered = text(reply["result"]);
    if (!rendered.empty()) std::cout << rendered << (rendered.back() == '\n' ? "" : "\n");
  }
  if (!reply.value("ok", false)) {
    std::cerr << "robotctl: " << reply["error"].value("code", "error") << ": "
              << reply["error"].value("message", "") << "\n";
    return kRefused;
  }
  return 0;
}

std::optional<int> FollowEvents(robotd::Client& client, const std::string& stream, const std::string& id_key,
                                uint64_t id, double wait_s,
                                const std::function<std::optional<int>(const json& message)>& handle) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (std::chrono::steady_clock::now() < deadline) {
    auto message = client.NextMessage(std::chrono::milliseconds(200));
    if (!message || message->value("event", "") != stream) continue;
    if ((*message)["data"].value(id_key, uint64_t{0}) != id) continue;
    if (std::optional<int> status = handle(*message)) return status;
  }
  return std::nullopt;
}

int WaitForGoal(robotd::Client& client, uint64_t goal_id, const Options& options, double wait_s,
                const ResultText& result_text) {
  const std::optional<int> status =
      FollowEvents(client, "nav", "goal_id", goal_id, wait_s, [&](const json& message) -> std::optional<int> {
        const json& data = message["data"];
        const std::string state = data.value("state", "");
        if (options.json_output) {
          std::cout << message.dump() << std::endl;
        } else {
          std::cout << EventText(message) << std::endl;
          if (state == "succeeded" && result_text && data.contains("result")) {
            std::cout << result_text(data["result"]) << std::endl;
          }
        }
        if (state == "succeeded") return 0;
        if (state == "failed" || state == "cancelled") return kRefused;
        return std::nullopt;
      });
  if (status) return *status;
  std::cerr << "robotctl: goal " << goal_id << " did not end within " << wait_s << " s (it keeps running)\n";
  return kRefused;
}

}  // namespace robotctl
