#include "footfall/services/signals.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <poll.h>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace footfall::services {

namespace {

// The handler may only touch lock-free atomics and call async-signal-safe functions (write, signal,
// raise). Waiters poll the read end of a pipe that the handler makes readable and nobody drains, so
// every present and future waiter wakes.
std::atomic<bool> g_requested{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_signals_received{0};
std::atomic<int> g_read_fd{-1};
std::atomic<int> g_write_fd{-1};
std::once_flag g_pipe_once;
std::once_flag g_install_once;

void WakeWaiters() {
  const int fd = g_write_fd.load();
  if (fd >= 0) {
    const char byte = 1;
    [[maybe_unused]] ssize_t n = ::write(fd, &byte, 1);  // non-blocking; one byte is enough
  }
}

extern "C" void OnShutdownSignal(int signal_number) {
  if (g_signals_received.fetch_add(1) > 0) {  // second signal: its default action, now
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_signal.store(signal_number);
  g_requested.store(true);
  const int saved_errno = errno;
  WakeWaiters();
  errno = saved_errno;
}

void CreatePipe() {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("shutdown pipe: ") + std::strerror(errno));
  for (int fd : fds) {
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  }
  g_read_fd.store(fds[0]);
  g_write_fd.store(fds[1]);
}

void EnsurePipe() { std::call_once(g_pipe_once, CreatePipe); }

void Install() {
  EnsurePipe();
  struct sigaction action {};
  action.sa_handler = OnShutdownSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int signal_number : {SIGINT, SIGTERM})
    if (::sigaction(signal_number, &action, nullptr) != 0)
      throw std::runtime_error(std::string("sigaction: ") + std::strerror(errno));
  std::signal(SIGPIPE, SIG_IGN);
}

}  // namespace

void InstallShutdownHandlers() { std::call_once(g_install_once, Install); }

bool ShutdownRequested() { return g_requested.load(); }

void RequestShutdown() {
  g_requested.store(true);
  WakeWaiters();  // no pipe yet: no waiter either (WaitForShutdown creates it before checking the flag)
}

int ShutdownSignal() { return g_signal.load(); }

bool WaitForShutdown(std::chrono::milliseconds timeout) {
  EnsurePipe();
  if (g_requested.load()) return true;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return g_requested.load();
    pollfd fd{g_read_fd.load(), POLLIN, 0};
    const int ready = ::poll(&fd, 1, static_cast<int>(left.count()));
    if (ready > 0 || g_requested.load()) return g_requested.load();
    if (ready < 0 && errno != EINTR) return g_requested.load();
  }
}

}  // namespace footfall::services
