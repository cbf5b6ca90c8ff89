#pragma once
// A child process for tests and benchmarks that run the pipeline for real.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace footfall::testing_support {

using namespace std::chrono_literals;

/// A child process for the tests and benchmarks, started with posix_spawn (safe from a
/// multithreaded parent), its output in `log` (stdout and stderr; an empty path: the parent's).
/// Killed (SIGKILL) and reaped on destruction. Throws if it cannot be started.
class Process {
 public:
  Process(std::vector<std::string> args, const std::filesystem::path& log = {}) : log_(log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    if (!log.empty()) {
      posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, 1, 2);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("posix_spawn " + args[0] + ": " + std::strerror(rc));
  }
  ~Process() { Stop(SIGKILL); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  int pid() const { return pid_; }
  /// Sends `sig` (nothing once reaped).
  void Signal(int sig) {
    if (pid_ > 0) kill(pid_, sig);
  }
  /// Sends `sig` and waits; returns the exit code (-signal if killed).
  int Stop(int sig = SIGTERM) {
    Signal(sig);
    return Wait();
  }
  /// Waits for the exit; returns the exit code (-signal if killed).
  int Wait() {
    if (pid_ > 0) {
      int status = 0;
      while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      Reaped(status);
    }
    return exit_code_;
  }
  /// Waits up to `timeout`; true (and the raw wait status) if it exited by then.
  bool Wait(std::chrono::milliseconds timeout, int* status = nullptr) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0) {
      int s = 0;
      const pid_t done = waitpid(pid_, &s, WNOHANG);
      if (done == pid_) {
        Reaped(s);
        break;
      }
      if ((done < 0 && errno != EINTR) || std::chrono::steady_clock::now() >= end) return false;
      std::this_thread::sleep_for(10ms);
    }
    if (status != nullptr) *status = raw_status_;
    return true;
  }
  std::string Log() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  /// Waits until the log contains `text`.
  bool WaitForLog(const std::string& text, std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      if (Log().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

 private:
  void Reaped(int status) {
    pid_ = -1;
    raw_status_ = status;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

  pid_t pid_ = -1;
  int exit_code_ = -1;
  int raw_status_ = 0;
  std::filesystem::path log_;
};

/// The whole text of a file ("" if it cannot be read).
inline std::string ReadText(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace footfall::testing_support
