#pragma once
/// @file deployment.h
/// @brief A deployment file (YAML, docs/deployment.md): the processes footfall-launch starts on one
///        host, each with its command, arguments, environment, CPU pinning and restart policy.
///
///   domain: 0                      # optional: FOOTFALL_DOMAIN of every process
///   profile: local                 # optional: FOOTFALL_PROFILE (local | lan | discovery-server | secure | FILE)
///   environment: {NAME: value}     # optional: for every process
///   log_dir: logs                  # optional: each process's output also in <log_dir>/<name>.log
///   stop_timeout: 5                # optional: seconds from SIGTERM to SIGKILL when stopping
///   processes:
///     - name: planner              # unique; with count, instances are planner-1, planner-2, ...
///       command: footfall-planner  # a name looked up beside footfall-launch, then on PATH; or a path
///       args: [--id, "{host}-{name}"]  # {index} (1-based), {name} (the instance's) and {host} (this
///                                      # host's name, or FOOTFALL_HOST if set) are replaced in args
///                                      # and environment
///       environment: {NAME: value}
///       count: auto                # a number, or auto: one per CPU this launcher may run on (default 1)
///       cpus: per-instance         # "0,2-3" (sched_setaffinity) or per-instance: the i-th allowed CPU
///       restart: on-failure        # never | on-failure (default) | always
///       backoff: {initial: 0.5, max: 10}  # seconds before a restart, doubling per quick failure
///       optional: false            # true: skipped with a note when the command is not found
///
/// Before it is read, `${NAME}` and `${NAME:-default}` anywhere in the file are replaced by the
/// environment variable NAME (services/profiles.h, as in the profile files): one file serves hosts
/// that differ only in addresses or counts.

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace footfall::launch {

/// A deployment file that cannot be used; the message names the file and the field.
class DeploymentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RestartPolicy { kNever, kOnFailure, kAlways };

/// One `processes:` entry as written.
struct ProcessSpec {
  std::string name;
  std::string command;
  std::vector<std::string> args;
  std::map<std::string, std::string> environment;
  int count = 1;  ///< 0: auto (one per CPU)
  bool counted = false;  ///< `count` given: instances are named <name>-1, <name>-2, ... (also for one)
  std::string cpus;  ///< empty: no pinning; "per-instance"; else a CPU list
  RestartPolicy restart = RestartPolicy::kOnFailure;
  double backoff_initial_s = 0.5;
  double backoff_max_s = 10.0;
  bool optional = false;
};

/// A whole deployment file.
struct Deployment {
  std::string file;  ///< where it was read from
  std::string domain;   ///< empty: not set
  std::string profile;  ///< empty: not set
  std::map<std::string, std::string> environment;
  std::string log_dir;  ///< empty: no log files
  double stop_timeout_s = 5.0;
  std::vector<ProcessSpec> processes;
};

/// Reads and checks `file`.
/// @throws DeploymentError "FILE: FIELD: what is wrong" (FIELD e.g. processes[2].count).
Deployment LoadDeployment(const std::string& file);

/// Parses deployment text; `file` only names it in errors.
Deployment ParseDeployment(const std::string& text, const std::string& file);

/// One process to run: an expanded instance of a ProcessSpec.
struct Instance {
  std::string name;        ///< e.g. planner-2
  std::string command;     ///< resolved executable path (empty: optional and not found)
  std::vector<std::string> argv;  ///< argv[0] is the command as written
  std::map<std::string, std::string> environment;  ///< set on top of the launcher's environment
  std::vector<int> cpus;   ///< empty: not pinned
  RestartPolicy restart = RestartPolicy::kOnFailure;
  double backoff_initial_s = 0.5;
  double backoff_max_s = 10.0;
  bool optional = false;
};

/// The instances of `deployment`: counts expanded (auto = allowed_cpus.size()), {index}/{name}
/// replaced, per-instance CPUs assigned round-robin from `allowed_cpus`, the deployment's domain,
/// profile and environment merged under each process's own, and commands found with
/// `find_command` (returns "" if not found).
/// @throws DeploymentError naming the process if a required command is not found or a CPU list is
///         not among allowed_cpus.
std::vector<Instance> ExpandInstances(const Deployment& deployment, const std::vector<int>& allowed_cpus,
                                      const std::function<std::string(const std::string&)>& find_command);

/// The executable `command` names: a path (with '/') as given if executable; else the first
/// executable file of that name in `search_dirs`. "" if none.
std::string FindExecutable(const std::string& command, const std::vector<std::string>& search_dirs);

/// The CPUs this process may run on (sched_getaffinity), in ascending order.
std::vector<int> AllowedCpus();

std::string RestartPolicyName(RestartPolicy policy);

}  // namespace footfall::launch
