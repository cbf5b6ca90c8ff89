#include "footfall/launch/supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace footfall::launch {

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kSelf = "footfall-launch";

/// One instance's run-time state.
struct Child {
  const Instance* spec = nullptr;
  pid_t pid = -1;          ///< running process (its group id too); -1: not running
  int out = -1;            ///< read end of its stdout/stderr pipe; -1: closed
  std::string partial;     ///< output after its last newline
  FILE* log = nullptr;     ///< <log_dir>/<name>.log
  Clock::time_point started;
  Clock::time_point restart_at;
  bool waiting = false;    ///< a restart is due at restart_at
  bool done = false;       ///< will not run again
  int quick_exits = 0;     ///< consecutive exits before stable_after
  int restarts = 0;
};

class Supervisor {
 public:
  Supervisor(const std::vector<Instance>& instances, const SupervisorOptions& options) : options_(options) {
    for (const auto& in : instances) {
      auto child = std::make_unique<Child>();
      child->spec = &in;
      width_ = std::max(width_, in.name.size());
      children_.push_back(std::move(child));
    }
    width_ = std::max(width_, std::strlen(kSelf));
  }

  int Run() {
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    signal(SIGPIPE, SIG_IGN);  // a closed output pipe must not end the supervision (children: default)
    sigset_t set;
    sigemptyset(&set);
    for (int sig : {SIGCHLD, SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, sig);
    sigprocmask(SIG_BLOCK, &set, nullptr);
    signal_fd_ = signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
    if (signal_fd_ < 0) {
      Note("cannot watch signals: %s", std::strerror(errno));
      return kExitUsage;
    }
    if (!options_.log_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(options_.log_dir, ec);
      if (ec) {
        Note("log_dir %s: %s", options_.log_dir.c_str(), ec.message().c_str());
        return kExitUsage;
      }
    }
    for (auto& c : children_) {
      if (c->spec->command.empty()) {
        Note("%s: optional, '%s' is not installed: skipped", c->spec->name.c_str(), c->spec->argv[0].c_str());
        c->done = true;
        continue;
      }
      Start(*c);
    }
    Loop();
    for (auto& c : children_)
      if (c->log != nullptr) std::fclose(c->log);
    int status = failed_ ? kExitFailed : killed_ ? kExitKilled : kExitStopped;
    Note("stopped (exit status %d: %s)", status,
         status == kExitFailed ? "a process failed for good" : status == kExitKilled ? "some process needed SIGKILL" : "clean");
    return status;
  }

 private:
  void Note(const char* format, ...) __attribute__((format(printf, 2, 3))) {
    char text[2048];
    va_list args;
    va_start(args, format);
    std::vsnprintf(text, sizeof text, format, args);
    va_end(args);
    Emit(kSelf, text);
  }

  void Emit(const std::string& who, const std::string& line) {
    std::fprintf(stdout, "%-*s | %s\n", static_cast<int>(width_), who.c_str(), line.c_str());
    std::fflush(stdout);
  }

  void Start(Child& c) {
    const Instance& in = *c.spec;
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
      Note("%s: pipe: %s", in.name.c_str(), std::strerror(errno));
      Exited(c, -1, 0);
      return;
    }
    // Everything the child needs is built before fork: after it, only async-signal-safe calls.
    std::vector<std::string> env_strings;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry = *e;
      const std::string name = entry.substr(0, entry.find('='));
      if (in.environment.count(name) == 0) env_strings.push_back(entry);
    }
    for (const auto& [name, value] : in.environment) env_strings.push_back(name + "=" + value);
    std::vector<char*> envp, argv;
    for (auto& e : env_strings) envp.push_back(e.data());
    envp.push_back(nullptr);
    std::vector<std::string> args = in.argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    cpu_set_t cpus;
    CPU_ZERO(&cpus);
    for (int cpu : in.cpus) CPU_SET(cpu, &cpus);
    const pid_t parent = getpid();
    const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);

    const pid_t pid = fork();
    if (pid == 0) {
      setpgid(0, 0);
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);  // the launcher died before prctl
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      signal(SIGPIPE, SIG_DFL);  // an ignored signal would stay ignored across exec
      if (devnull >= 0) dup2(devnull, 0);
      dup2(fds[1], 1);
      dup2(fds[1], 2);
      if (!in.cpus.empty() && sched_setaffinity(0, sizeof cpus, &cpus) != 0) {
        dprintf(2, "footfall-launch: sched_setaffinity: %s\n", strerror(errno));
        _exit(126);
      }
      execve(in.command.c_str(), argv.data(), envp.data());
      dprintf(2, "footfall-launch: cannot run %s: %s\n", in.command.c_str(), strerror(errno));
      _exit(127);
    }
    if (devnull >= 0) close(devnull);
    close(fds[1]);
    if (pid < 0) {
      close(fds[0]);
      Note("%s: fork: %s", in.name.c_str(), std::strerror(errno));
      Exited(c, -1, 0);
      return;
    }
    setpgid(pid, pid);  // also here: no race with a signal to the group
    fcntl(fds[0], F_SETFL, O_NONBLOCK);
    if (c.out >= 0) close(c.out);  // the last run's pipe, if a grandchild still held it
    c.out = fds[0];
    c.partial.clear();
    c.pid = pid;
    c.started = Clock::now();
    c.waiting = false;
    std::string cpu_text;
    for (int cpu : in.cpus) {  // (appended, not "," + ...: GCC 12 warns falsely, -Wrestrict)
      if (!cpu_text.empty()) cpu_text += ',';
      cpu_text += std::to_string(cpu);
    }
    Note("%s: started pid %d%s%s", in.name.c_str(), pid, cpu_text.empty() ? "" : ", cpus ", cpu_text.c_str());
    if (!options_.log_dir.empty()) {
      if (c.log == nullptr) {
        const auto file = std::filesystem::path(options_.log_dir) / (in.name + ".log");
        c.log = std::fopen(file.c_str(), "a");
      }
      if (c.log != nullptr) {
        std::fprintf(c.log, "--- %s: started pid %d\n", kSelf, pid);
        std::fflush(c.log);
      }
    }
  }

  /// `c`'s process ended with wait status `status` (or could not start: pid -1).
  void Exited(Child& c, pid_t pid, int status) {
    const Instance& in = *c.spec;
    const double ran = pid > 0 ? std::chrono::duration<double>(Clock::now() - c.started).count() : 0.0;
    const bool clean = pid > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    std::string how = pid < 0 ? "could not start"
                      : WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                          : std::string("killed by ") + sigabbrev_np(WTERMSIG(status));
    if (pid > 0 && kill(-pid, SIGKILL) == 0) how += "; killed what was left of its process group";
    c.pid = -1;
    char ran_text[32];
    std::snprintf(ran_text, sizeof ran_text, "%.1f", ran);
    if (stopping_) {
      Note("%s: %s after %s s", in.name.c_str(), how.c_str(), ran_text);
      c.done = true;
      return;
    }
    const bool restart = in.restart == RestartPolicy::kAlways || (in.restart == RestartPolicy::kOnFailure && !clean);
    if (!restart) {
      Note("%s: %s after %s s; restart %s: not restarted", in.name.c_str(), how.c_str(), ran_text,
           RestartPolicyName(in.restart).c_str());
      c.done = true;
      if (!clean) {
        failed_ = true;
        Note("%s failed for good: stopping the deployment", in.name.c_str());
        BeginStop();
      }
      return;
    }
    if (ran >= options_.stable_after_s) c.quick_exits = 0;
    const double delay = std::min(in.backoff_max_s, in.backoff_initial_s * std::pow(2.0, c.quick_exits));
    ++c.quick_exits;
    ++c.restarts;
    c.waiting = true;
    c.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(delay));
    Note("%s: %s after %s s; restart %d in %.1f s", in.name.c_str(), how.c_str(), ran_text, c.restarts, delay);
  }

  void BeginStop() {
    if (stopping_) return;
    stopping_ = true;
    stop_deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options_.stop_timeout_s));
    for (auto& c : children_) {
      if (c->waiting) {
        c->waiting = false;
        c->done = true;
      }
      if (c->pid > 0) kill(-c->pid, SIGTERM);
    }
  }

  void KillAll(const char* why) {
    for (auto& c : children_) {
      if (c->pid > 0) {
        Note("%s: %s: SIGKILL", c->spec->name.c_str(), why);
        kill(-c->pid, SIGKILL);
        killed_ = true;
      }
    }
  }

  void ReadOutput(Child& c) {
    char buffer[8192];
    while (true) {
      const ssize_t n = read(c.out, buffer, sizeof buffer);
      if (n > 0) {
        c.partial.append(buffer, static_cast<size_t>(n));
        size_t start = 0;
        for (size_t nl = c.partial.find('\n'); nl != std::string::npos; nl = c.partial.find('\n', start)) {
          Line(c, c.partial.substr(start, nl - start));
          start = nl + 1;
        }
        c.partial.erase(0, start);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
      if (!c.partial.empty()) Line(c, c.partial);  // EOF (or error): the rest, then close
      c.partial.clear();
      close(c.out);
      c.out = -1;
      return;
    }
  }

  void Line(Child& c, const std::string& line) {
    Emit(c.spec->name, line);
    if (c.log != nullptr) {
      std::fprintf(c.log, "%s\n", line.c_str());
      std::fflush(c.log);
    }
  }

  void Reap() {
    while (true) {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, WNOHANG);
      if (pid <= 0) return;
      for (auto& c : children_)
        if (c->pid == pid) Exited(*c, pid, status);
      // Any other pid: an orphan of a child's group, re-parented to this subreaper, now reaped.
    }
  }

  void HandleSignals() {
    signalfd_siginfo info;
    while (read(signal_fd_, &info, sizeof info) == static_cast<ssize_t>(sizeof info)) {
      if (info.ssi_signo == SIGCHLD) continue;  // Reap() runs after every wake-up
      if (stopping_) {
        KillAll("second stop request");
      } else {
        Note("%s: stopping every process (SIGTERM, SIGKILL after %.1f s)", sigabbrev_np(static_cast<int>(info.ssi_signo)),
             options_.stop_timeout_s);
        BeginStop();
      }
    }
  }

  bool AnythingLeft() const {
    for (const auto& c : children_)
      if (c->pid > 0 || c->waiting) return true;
    return false;
  }

  void Loop() {
    Clock::time_point drain_until{};
    while (true) {
      Reap();
      const auto now = Clock::now();
      if (!AnythingLeft()) {
        // Every process has ended: take what is still in the pipes (a short while at most).
        if (drain_until == Clock::time_point{}) drain_until = now + std::chrono::milliseconds(300);
        bool open = false;
        for (const auto& c : children_) open = open || c->out >= 0;
        if (!open || now >= drain_until) return;
      }
      if (stopping_ && now >= stop_deadline_) {
        KillAll("still running after the stop timeout");
        stop_deadline_ = Clock::time_point::max();
      }
      auto wake = now + std::chrono::seconds(1);
      if (stopping_ && stop_deadline_ != Clock::time_point::max()) wake = std::min(wake, stop_deadline_);
      if (drain_until != Clock::time_point{}) wake = std::min(wake, drain_until);
      for (auto& c : children_) {
        if (!c->waiting) continue;
        if (c->restart_at <= now) Start(*c);
        else wake = std::min(wake, c->restart_at);
      }
      std::vector<pollfd> fds{{signal_fd_, POLLIN, 0}};
      std::vector<Child*> owners{nullptr};
      for (auto& c : children_) {
        if (c->out < 0) continue;
        fds.push_back({c->out, POLLIN, 0});
        owners.push_back(c.get());
      }
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(wake - Clock::now()).count();
      if (poll(fds.data(), fds.size(), static_cast<int>(std::clamp<long long>(ms, 0, 1000))) < 0 && errno != EINTR) {
        Note("poll: %s", std::strerror(errno));
        BeginStop();
      }
      if (fds[0].revents & POLLIN) HandleSignals();
      for (size_t i = 1; i < fds.size(); ++i)
        if (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) ReadOutput(*owners[i]);
    }
  }

  SupervisorOptions options_;
  std::vector<std::unique_ptr<Child>> children_;
  size_t width_ = 0;
  int signal_fd_ = -1;
  bool stopping_ = false;
  bool failed_ = false;
  bool killed_ = false;
  Clock::time_point stop_deadline_{};
};

}  // namespace

int Supervise(const std::vector<Instance>& instances, const SupervisorOptions& options) {
  Supervisor supervisor(instances, options);
  return supervisor.Run();
}

}  // namespace footfall::launch
