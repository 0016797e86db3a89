#pragma once
// Human-readable renderings of daemon replies and events (robotctl's default output).
#include <string>

#include <nlohmann/json.hpp>

namespace robotctl {

std::string StatusText(const nlohmann::json& status);
std::string EventText(const nlohmann::json& event);
std::string PtuText(const nlohmann::json& status);
std::string BaseText(const nlohmann::json& status);

}  // namespace robotctl
