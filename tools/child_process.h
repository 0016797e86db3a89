#pragma once
// The evaluation tools' child process (robotd-evaluate-goto, robotd-soak): a program started
// with its output to a log file (written anew), killed with its parent so that an interrupted tool leaves no
// daemon behind.
#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace robotd::tools {

// Starts `argv` (argv[0] a path, not searched in PATH) with stdout and stderr written to
// `log`; returns its pid (-1 when fork fails). An exec failure exits the child with 127.
inline pid_t SpawnLogged(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    std::FILE* out = std::fopen(log.c_str(), "w");
    if (out) {
      ::dup2(fileno(out), 1);
      ::dup2(fileno(out), 2);
    }
    std::vector<char*> args;
    for (const auto& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::perror("execv");
    ::_exit(127);
  }
  return pid;
}

}  // namespace robotd::tools
