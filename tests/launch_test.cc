// footfall-launch (issue 16 item 1): deployment files with errors that name the field and the file;
// supervision of real processes (output prefixed, restart with backoff, CPU pinning, SIGTERM then
// SIGKILL to whole process groups, nothing left behind, the exit status); and deploy/local.yaml
// running the pipeline, which survives a killed planner and a killed gateway and answers a client
// that is given no flags. Domains 200-209, directories /tmp/footfall_deploy_launch_*.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "footfall/launch/deployment.h"
#include "process.h"
#include "process_test_fixture.h"

namespace fs = std::filesystem;
using namespace footfall::launch;
using namespace std::chrono_literals;
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;
using footfall::testing_support::ReadText;

namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    (void)ParseDeployment(yaml, "d.yaml");
  } catch (const DeploymentError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DeploymentFile, ErrorsNameTheFileAndTheField) {
  EXPECT_EQ(ErrorOf("processes: []"), "d.yaml: processes: must be a non-empty list");
  EXPECT_EQ(ErrorOf("domian: 3\nprocesses: [{name: a, command: x}]"),
            "d.yaml: domian: unknown field (known: domain, environment, log_dir, processes, profile, stop_timeout)");
  EXPECT_EQ(ErrorOf("processes: [{name: a}]"), "d.yaml: processes[0].command: missing");
  EXPECT_EQ(ErrorOf("processes: [{name: a, command: x}, {name: a, command: y}]"),
            "d.yaml: processes[1].name: 'a' is used twice");
  EXPECT_EQ(ErrorOf("processes: [{name: a, command: x, count: 0}]"),
            "d.yaml: processes[0].count: must be auto or a number from 1 to 256, not '0'");
  EXPECT_EQ(ErrorOf("processes: [{name: a, command: x, restart: sometimes}]"),
            "d.yaml: processes[0].restart: must be never, on-failure or always, not 'sometimes'");
  EXPECT_EQ(ErrorOf("processes: [{name: a, command: x, backoff: {initial: 2, max: 1}}]"),
            "d.yaml: processes[0].backoff.max: is below backoff.initial");
  EXPECT_EQ(ErrorOf("domain: 300\nprocesses: [{name: a, command: x}]"),
            "d.yaml: domain: must be a DDS domain id from 0 to 232, not '300'");
  EXPECT_NE(ErrorOf("processes: [{name: a, command: x, cpus: 3-1}]").find("d.yaml: processes[0].cpus: "), std::string::npos);
  unsetenv("FOOTFALL_TEST_UNSET");
  EXPECT_EQ(ErrorOf("processes: [{name: a, command: \"${FOOTFALL_TEST_UNSET}\"}]"),
            "d.yaml uses ${FOOTFALL_TEST_UNSET}, but the environment variable FOOTFALL_TEST_UNSET is not set "
            "(${FOOTFALL_TEST_UNSET:-default} gives a default)");
  EXPECT_NE(ErrorOf("processes: [{name: a, command: [x}").find("d.yaml: not YAML"), std::string::npos);
}

TEST(DeploymentFile, InstancesExpandCountsPlaceholdersAndCpus) {
  setenv("FOOTFALL_TEST_PLANNERS", "auto", 1);
  setenv("FOOTFALL_HOST", "hostx", 1);
  const Deployment d = ParseDeployment(R"(
domain: 7
profile: lan
environment: {A: "1"}
processes:
  - {name: gw, command: footfall-gateway, args: [--state-dir, "s/{name}"]}
  - name: planner
    command: footfall-planner
    count: ${FOOTFALL_TEST_PLANNERS}
    cpus: per-instance
    args: [--id, "{host}-{name}"]
    environment: {N: "{index}"}
  - {name: rec, command: footfall-record, optional: true}
)",
                                       "d.yaml");
  const auto found = [](const std::string& c) {
    return c == "footfall-record" || c == "nothere" ? std::string() : "/bin/" + c;
  };
  const auto in = ExpandInstances(d, {1, 3, 5}, found);
  unsetenv("FOOTFALL_HOST");
  ASSERT_EQ(in.size(), 5u);
  EXPECT_EQ(in[0].name, "gw");
  EXPECT_EQ(in[0].argv, (std::vector<std::string>{"footfall-gateway", "--state-dir", "s/gw"}));
  EXPECT_TRUE(in[0].cpus.empty());
  EXPECT_EQ(in[0].environment.at("FOOTFALL_DOMAIN"), "7");
  EXPECT_EQ(in[0].environment.at("FOOTFALL_PROFILE"), "lan");
  EXPECT_EQ(in[0].environment.at("A"), "1");
  for (int k = 1; k <= 3; ++k) {
    const Instance& p = in[static_cast<size_t>(k)];
    EXPECT_EQ(p.name, "planner-" + std::to_string(k));
    EXPECT_EQ(p.command, "/bin/footfall-planner");
    EXPECT_EQ(p.argv.back(), "hostx-planner-" + std::to_string(k));
    EXPECT_EQ(p.cpus, std::vector<int>{2 * k - 1});
    EXPECT_EQ(p.environment.at("N"), std::to_string(k));
  }
  EXPECT_TRUE(in[4].command.empty());  // optional, not installed: skipped at run time
  const Deployment missing = ParseDeployment("processes: [{name: a, command: nothere}]", "d.yaml");
  try {
    (void)ExpandInstances(missing, {0}, found);
    ADD_FAILURE() << "a missing required command was accepted";
  } catch (const DeploymentError&) {
  }
  const Deployment pinned = ParseDeployment("processes: [{name: a, command: x, cpus: \"4\"}]", "d.yaml");
  EXPECT_THROW((void)ExpandInstances(pinned, {0, 1}, found), DeploymentError);
}

/// footfall-launch on deployment files written by the test.
class Launch : public ProcessTest {
 protected:
  Launch() : ProcessTest("footfall_deploy_launch_") {}
  void TearDown() override {
    launcher_.reset();
    CleanUp();
  }
  fs::path Write(const std::string& name, const std::string& text) {
    const fs::path file = dir_ / name;
    std::ofstream(file) << text;
    return file;
  }
  Process& Start(const fs::path& file, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_LAUNCH, file.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    launcher_ = std::make_unique<Process>(args, dir_ / "launch.log");
    return *launcher_;
  }
  /// The pid footfall-launch last reported for `name` ("NAME: started pid N"); -1 if none.
  int PidOf(const std::string& name) const {
    const std::string log = launcher_->Log();
    const std::regex started(name + ": started pid ([0-9]+)");
    int pid = -1;
    for (auto it = std::sregex_iterator(log.begin(), log.end(), started); it != std::sregex_iterator(); ++it)
      pid = std::stoi((*it)[1]);
    return pid;
  }
  int WaitForPid(const std::string& name, int other_than, std::chrono::milliseconds timeout) const {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      const int pid = PidOf(name);
      if (pid > 0 && pid != other_than) return pid;
      std::this_thread::sleep_for(50ms);
    }
    return -1;
  }
  /// Launches one /bin/sh process "sh" running `script` (PIDFILE in it: a file it writes a pid to;
  /// it prints "up" when ready) under the top-level fields `top`; the pid in PIDFILE once it is up
  /// (-1 if it never comes up).
  int StartShell(const std::string& top, std::string script) {
    const fs::path pid_file = dir_ / "sh.pid";
    script.replace(script.find("PIDFILE"), 7, pid_file.string());
    Start(Write("d.yaml", top + "\nprocesses:\n  - {name: sh, command: /bin/sh, args: [-c, \"" + script + "\"]}\n"));
    if (!WaitForLine("sh +\\| up", 5s)) return -1;
    return ReadPid(pid_file);
  }
  /// Waits until a line of the launcher's output matches `pattern` (a regular expression).
  bool WaitForLine(const std::string& pattern, std::chrono::milliseconds timeout) const {
    const std::regex line(pattern);
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      const std::string log = launcher_->Log();
      if (std::regex_search(log, line)) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  /// Running (a zombie is not: a killed grandchild stays one until whoever inherits it reaps it,
  /// and PID 1 of a container may never do so).
  static bool Alive(int pid) {
    if (pid <= 0 || kill(pid, 0) != 0) return false;
    std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
    std::string text{std::istreambuf_iterator<char>(stat), {}};
    const size_t close = text.rfind(')');
    if (close == std::string::npos || close + 2 >= text.size()) return false;  // gone meanwhile
    const char state = text[close + 2];
    return state != 'Z' && state != 'X';
  }
  /// Not running within `timeout` (a SIGKILL is delivered asynchronously).
  static bool GoneWithin(int pid, std::chrono::milliseconds timeout = std::chrono::milliseconds(2000)) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (Alive(pid) && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return !Alive(pid);
  }
  static int ReadPid(const fs::path& file) {
    std::ifstream in(file);
    int pid = -1;
    in >> pid;
    return pid;
  }

  std::unique_ptr<Process> launcher_;
};

TEST_F(Launch, RestartsWithBackoffPinsPrefixesAndStopsCleanly) {
  const fs::path file = Write("d.yaml", R"(
log_dir: )" + (dir_ / "logs").string() + R"(
processes:
  - name: crasher
    command: /bin/sh
    args: [-c, "echo crash run; exit 3"]
    backoff: {initial: 0.1, max: 0.4}
  - name: pinned
    command: /bin/sh
    count: 2
    cpus: per-instance
    args: [-c, "grep Cpus_allowed_list /proc/self/status; echo N=$N; exec sleep 60"]
    environment: {N: "{index}"}
)");
  Process& launch = Start(file);
  ASSERT_TRUE(launch.WaitForLog("restart 4 in 0.4 s", 10s)) << launch.Log();
  const std::string log = launch.Log();
  EXPECT_NE(log.find("restart 1 in 0.1 s"), std::string::npos) << log;
  EXPECT_NE(log.find("restart 2 in 0.2 s"), std::string::npos) << log;
  EXPECT_NE(log.find("restart 3 in 0.4 s"), std::string::npos) << log;  // capped at backoff.max
  EXPECT_TRUE(WaitForLine("crasher +\\| crash run", 1s)) << log;
  const auto cpus = footfall::launch::AllowedCpus();
  ASSERT_TRUE(WaitForLine("pinned-1 +\\| Cpus_allowed_list:\t" + std::to_string(cpus[0]) + "\n", 5s)) << launch.Log();
  ASSERT_TRUE(WaitForLine("pinned-2 +\\| Cpus_allowed_list:\t" + std::to_string(cpus[1 % cpus.size()]) + "\n", 5s))
      << launch.Log();
  ASSERT_TRUE(WaitForLine("pinned-2 +\\| N=2", 5s)) << launch.Log();
  EXPECT_NE(ReadText(dir_ / "logs" / "pinned-1.log").find("N=1"), std::string::npos);
  const int sleeper = PidOf("pinned-1");
  launch.Signal(SIGTERM);
  int status = 0;
  ASSERT_TRUE(launch.Wait(10s, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << launch.Log();
  EXPECT_TRUE(GoneWithin(sleeper));
  EXPECT_NE(launch.Log().find("pinned-1: killed by TERM"), std::string::npos) << launch.Log();
}

TEST_F(Launch, KillsWhatIgnoresSigtermAndLeavesNoOrphans) {
  // The child ignores SIGTERM and leaves a grandchild in its process group.
  const int grandchild = StartShell("stop_timeout: 0.5", "trap '' TERM; sleep 60 & echo $! > PIDFILE; echo up; wait");
  Process& launch = *launcher_;
  ASSERT_TRUE(Alive(grandchild)) << launch.Log();
  launch.Signal(SIGINT);
  int status = 0;
  ASSERT_TRUE(launch.Wait(10s, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 3) << launch.Log();  // needed SIGKILL
  EXPECT_NE(launch.Log().find("still running after the stop timeout: SIGKILL"), std::string::npos) << launch.Log();
  EXPECT_TRUE(GoneWithin(grandchild));
}

TEST_F(Launch, FailureWithoutRestartStopsTheRestAndSaysSo) {
  const fs::path file = Write("d.yaml", R"(
processes:
  - {name: worker, command: /bin/sleep, args: ["60"]}
  - {name: once, command: /bin/sh, args: [-c, "sleep 0.3; exit 4"], restart: never}
)");
  Process& launch = Start(file);
  int status = 0;
  ASSERT_TRUE(launch.Wait(10s, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << launch.Log();
  EXPECT_NE(launch.Log().find("once: exited with status 4"), std::string::npos) << launch.Log();
  EXPECT_NE(launch.Log().find("worker: killed by TERM"), std::string::npos) << launch.Log();
  // A bad file: exit status 2, nothing started, the error names file and field.
  const fs::path bad = Write("bad.yaml", "processes: [{name: a, command: /bin/true, count: many}]");
  Process& rejected = Start(bad);
  ASSERT_TRUE(rejected.Wait(10s, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2);
  EXPECT_NE(rejected.Log().find(bad.string() + ": processes[0].count: must be auto or a number"), std::string::npos)
      << rejected.Log();
}

TEST_F(Launch, ChildrenGetSigtermWhenTheLauncherIsKilled) {
  const int child = StartShell("", "echo $$ > PIDFILE; echo up; exec sleep 60");
  Process& launch = *launcher_;
  ASSERT_TRUE(Alive(child)) << launch.Log();
  launch.Stop(SIGKILL);
  const auto end = std::chrono::steady_clock::now() + 5s;
  while (Alive(child) && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(20ms);
  EXPECT_FALSE(Alive(child)) << "PR_SET_PDEATHSIG did not end the child";
}

/// deploy/local.yaml with one planner per CPU on domain 200: a client with no flags but the domain
/// in the environment is answered; a killed planner and a killed gateway are restarted and the next
/// request is answered too; SIGTERM stops everything with exit status 0.
TEST_F(Launch, LocalDeploymentSurvivesKilledPlannerAndGateway) {
  domain_ = 200;
  setenv("FOOTFALL_DOMAIN", "200", 1);
  setenv("FOOTFALL_STATE", (dir_ / "state").c_str(), 1);
  unsetenv("FOOTFALL_PLANNERS");
  Process& launch = Start(FOOTFALL_LOCAL_DEPLOYMENT, {"--log-dir", (dir_ / "logs").string()});
  const size_t planners = footfall::launch::AllowedCpus().size();
  for (size_t k = 1; k <= planners; ++k)
    ASSERT_TRUE(WaitForLine("planner-" + std::to_string(k) + " +\\| .*ready on domain 200", 30s)) << launch.Log();
  ASSERT_TRUE(launch.WaitForLog("gateway ready on domain 200", 20s)) << launch.Log();
  auto plan = [&](const std::string& out) {
    Process client({FOOTFALL_CLIENT, "plan", "--problem", std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml", "--out",
                    (dir_ / out).string(), "--deadline", "60s"},
                   dir_ / (out + ".log"));
    int status = 0;
    if (!client.Wait(90s, &status)) return std::string("no answer within 90 s");
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? std::string() : ReadText(dir_ / (out + ".log"));
  };
  EXPECT_EQ(plan("first.json"), "");

  const int planner = PidOf("planner-1");
  const int gateway = PidOf("gateway");
  ASSERT_GT(planner, 0);
  ASSERT_GT(gateway, 0);
  kill(planner, SIGKILL);
  kill(gateway, SIGKILL);
  EXPECT_GT(WaitForPid("planner-1", planner, 10s), 0) << launch.Log();
  EXPECT_GT(WaitForPid("gateway", gateway, 10s), 0) << launch.Log();
  EXPECT_EQ(plan("second.json"), "");
  EXPECT_TRUE(fs::exists(dir_ / "second.json"));

  launch.Signal(SIGTERM);
  int status = 0;
  ASSERT_TRUE(launch.Wait(20s, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << launch.Log();
  EXPECT_TRUE(GoneWithin(PidOf("gateway-standby")));
  EXPECT_TRUE(GoneWithin(PidOf("planner-1")));
  unsetenv("FOOTFALL_DOMAIN");
  unsetenv("FOOTFALL_STATE");
}

}  // namespace
