#pragma once
// robotctl's navigation subcommands: localize, panorama, map (add-node, link, unlink, remove, list, show,
// render), sim (place, pose). Goals (panorama, map add-node) follow their "nav" events until they
// end unless --no-wait is given.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "daemon/client.h"
#include "tools/robotctl/output.h"

namespace robotctl {

// The final line(s) `robotctl goto --wait` prints.
std::string GotoResultText(const nlohmann::json& result);

class NavigationCli {
 public:
  void Add(CLI::App& app);
  // The exit status when one of these subcommands was given, else nullopt.
  std::optional<int> Run(robotd::Client& client, const Options& options);

 private:
  int RunGoal(robotd::Client& client, const Options& options, const std::string& cmd, const nlohmann::json& args,
              const ResultText& text = {});

  CLI::App *panorama_ = nullptr, *localize_ = nullptr;
  bool single_ = false;
  CLI::App *add_node_ = nullptr, *link_ = nullptr, *unlink_ = nullptr, *remove_ = nullptr, *list_ = nullptr,
           *show_ = nullptr, *render_ = nullptr;
  CLI::App *sim_place_ = nullptr, *sim_pose_ = nullptr, *sim_camera_fault_ = nullptr;
  std::string camera_fault_;
  bool no_wait_ = false;
  double wait_s_ = 300;
  bool replace_ = false;
  std::string name_, from_, to_, render_path_, spot_;
  std::optional<double> length_m_, x_m_, y_m_, theta_deg_;
};

}  // namespace robotctl
