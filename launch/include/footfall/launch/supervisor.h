#pragma once
/// @file supervisor.h
/// @brief Runs a deployment's instances (deployment.h) as child processes on this host and keeps
///        them running: each in a process group of its own, pinned to its CPUs, its output prefixed
///        with its name (and copied to <log_dir>/<name>.log), restarted with backoff by its policy;
///        SIGINT, SIGTERM or SIGHUP stop them all (SIGTERM to each group, SIGKILL after the stop
///        timeout). The launcher is the subreaper of everything its children start, and each child
///        gets SIGTERM should the launcher die (PR_SET_PDEATHSIG): nothing is left behind.

#include <string>
#include <vector>

#include "footfall/launch/deployment.h"

namespace footfall::launch {

/// footfall-launch's exit statuses.
enum ExitStatus : int {
  kExitStopped = 0,  ///< stopped on request and every process exited within the stop timeout, or all ended well
  kExitFailed = 1,   ///< a process failed and its policy does not restart it: the others were stopped
  kExitUsage = 2,    ///< bad command line or deployment file: nothing started
  kExitKilled = 3,   ///< stopped on request, but some process needed SIGKILL after the stop timeout
};

struct SupervisorOptions {
  std::string log_dir;          ///< empty: output only on stdout
  double stop_timeout_s = 5.0;  ///< SIGTERM → SIGKILL
  /// A process that ran at least this long before it exited restarts after backoff.initial again.
  double stable_after_s = 10.0;
};

/// Starts `instances` and supervises them until stopped (ExitStatus).
int Supervise(const std::vector<Instance>& instances, const SupervisorOptions& options);

}  // namespace footfall::launch
