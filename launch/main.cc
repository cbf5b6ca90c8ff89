// footfall-launch: runs a deployment file (deploy/local.yaml; docs/deployment.md) on this host:
// starts its processes, prefixes and collects their output, restarts crashed ones with backoff, and
// stops them all on Ctrl-C or SIGTERM. Exit status: 0 stopped cleanly, 1 a process failed for good,
// 2 bad command line or deployment file, 3 some process needed SIGKILL (supervisor.h).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "footfall/launch/deployment.h"
#include "footfall/launch/supervisor.h"

int main(int argc, char** argv) {
  using namespace footfall::launch;
  CLI::App app{"footfall-launch: runs a Footfall deployment file on this host (docs/deployment.md)"};
  std::string file, log_dir;
  double stop_timeout_s = -1;
  bool dry_run = false;
  app.add_option("deployment", file, "deployment file (YAML), e.g. deploy/local.yaml")->required();
  app.add_option("--log-dir", log_dir, "also write each process's output to DIR/<name>.log (overrides log_dir)");
  app.add_option("--stop-timeout", stop_timeout_s, "seconds from SIGTERM to SIGKILL when stopping (overrides stop_timeout)")
      ->check(CLI::Range(0.1, 600.0));
  app.add_flag("--dry-run", dry_run, "print the processes it would start, and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }

  // Programs are looked up beside footfall-launch first (an installed bin/, or the build tree's bin/),
  // then on PATH.
  std::vector<std::string> dirs;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(self.parent_path().string());
  if (const char* path = std::getenv("PATH")) {
    std::stringstream in(path);
    for (std::string dir; std::getline(in, dir, ':');) dirs.push_back(dir);
  }

  std::vector<Instance> instances;
  SupervisorOptions options;
  try {
    const Deployment deployment = LoadDeployment(file);
    instances = ExpandInstances(deployment, AllowedCpus(),
                                [&](const std::string& command) { return FindExecutable(command, dirs); });
    options.log_dir = log_dir.empty() ? deployment.log_dir : log_dir;
    options.stop_timeout_s = stop_timeout_s > 0 ? stop_timeout_s : deployment.stop_timeout_s;
  } catch (const DeploymentError& e) {
    std::fprintf(stderr, "footfall-launch: %s\n", e.what());
    return kExitUsage;
  }
  if (dry_run) {
    for (const auto& in : instances) {
      std::printf("%s:", in.name.c_str());
      if (in.command.empty()) std::printf(" (optional, %s not installed: skipped)", in.argv[0].c_str());
      else std::printf(" %s", in.command.c_str());
      for (size_t i = 1; i < in.argv.size(); ++i) std::printf(" %s", in.argv[i].c_str());
      std::printf(" [restart %s", RestartPolicyName(in.restart).c_str());
      if (!in.cpus.empty()) {
        std::printf(", cpus");
        for (size_t i = 0; i < in.cpus.size(); ++i) std::printf("%c%d", i == 0 ? ' ' : ',', in.cpus[i]);
      }
      for (const auto& [name, value] : in.environment) std::printf(", %s=%s", name.c_str(), value.c_str());
      std::printf("]\n");
    }
    return kExitStopped;
  }
  return Supervise(instances, options);
}
