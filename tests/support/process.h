#pragma once
// Runs the real binaries in end-to-end tests: a background process (the daemon) and a command
// whose exit status and output are captured (robotctl).
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace robotd::test_support {

inline std::string ReadFileText(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

class BackgroundProcess {
 public:
  // stdout and stderr go to `log_path`.
  BackgroundProcess(std::vector<std::string> argv, const std::filesystem::path& log_path,
                    std::vector<std::string> env = {}, const std::filesystem::path& stdin_path = {}) {
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ == 0) {
      // Dies with the test program, also when that aborts (a sanitizer report, a crash) before
      // the destructor could kill it: an orphaned daemon would keep eating CPU for the rest of
      // the run. (Fork from the test's main thread: the signal follows the forking thread.)
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
      if (!stdin_path.empty()) {
        // Read-write so that opening a FIFO does not wait for a writer.
        const int in = ::open(stdin_path.c_str(), O_RDWR);
        if (in >= 0) ::dup2(in, 0);
      }
      std::FILE* log = std::fopen(log_path.c_str(), "w");
      if (log != nullptr) {
        ::dup2(fileno(log), 1);
        ::dup2(fileno(log), 2);
      }
      for (const auto& assignment : env) ::putenv(const_cast<char*>(assignment.c_str()));
      std::vector<char*> args;
      for (auto& arg : argv) args.push_back(arg.data());
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      std::perror("execv");
      ::_exit(127);
    }
  }
  ~BackgroundProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      Wait(std::chrono::seconds(5));
    }
  }
  void Signal(int signal_number) const { ::kill(pid_, signal_number); }
  // Exit status, or nullopt if still running after `timeout`.
  std::optional<int> Wait(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!exited_) {
      int status = 0;
      const pid_t done = ::waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        exited_ = true;
        status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return status_;
  }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = -1;
};

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

inline std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Runs argv to completion, capturing stdout and stderr separately.
inline CommandResult RunCommand(const std::vector<std::string>& argv,
                                const std::filesystem::path& scratch_dir,
                                const std::string& env_prefix = "") {
  static std::atomic<int> counter = 0;  // tests run commands from several threads
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const auto out_path = scratch_dir / ("out-" + tag);
  const auto err_path = scratch_dir / ("err-" + tag);
  std::string command = env_prefix;
  for (const auto& arg : argv) command += ShellQuote(arg) + " ";
  command += ">" + ShellQuote(out_path.string()) + " 2>" + ShellQuote(err_path.string());
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = ReadFileText(out_path);
  result.err = ReadFileText(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return result;
}

}  // namespace robotd::test_support
