// Several hosts (issue 16 item 4): three network namespaces joined by veth links through a bridge
// on one machine. Host a runs the discovery server, the gateway and the warm-start service
// (deploy/hosts/gateway-host.yaml), hosts b and c one planner each (deploy/hosts/planner-host.yaml),
// all with the discovery-server profile and each host's own address as its only UDP interface. A
// request submitted on a is solved on b and c; c's link is cut while it solves a job: the job is
// requeued and the request still answered; the discovery server is killed and restarted by
// footfall-launch: a new client is answered and c, its link back, joins again. Every UDP socket of
// the Footfall processes is bound to its host's namespace address. Skipped, with the reason, where
// namespaces cannot be made (not root, no iproute2). Namespaces fft16-<pid>-{a,b,c}, addresses
// 198.18.16.0/24 (the benchmarking range, RFC 2544), domain 210, files /tmp/footfall_deploy_netns_*.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <regex>
#include <sstream>
#include <thread>

#include "process.h"
#include "process_test_fixture.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;
using footfall::testing_support::ReadText;

namespace {

/// Runs a shell command; its exit status (output in `output` if given).
int Shell(const std::string& command, std::string* output = nullptr) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen((command + " 2>&1").c_str(), "r"), pclose);
  if (!pipe) return -1;
  std::string text;
  std::array<char, 4096> buffer{};
  while (size_t n = fread(buffer.data(), 1, buffer.size(), pipe.get())) text.append(buffer.data(), n);
  const int status = pclose(pipe.release());
  if (output != nullptr) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int CountOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

constexpr const char* kPrefix = "fft16-";
constexpr const char* kSubnet = "198.18.16.";

/// Deletes fft16-<pid>-* namespaces whose test process is gone (a run that crashed).
void RemoveStaleNamespaces() {
  std::string list;
  if (Shell("ip netns list", &list) != 0) return;
  const std::regex entry(std::string("^") + kPrefix + "([0-9]+)-[a-z]+");
  std::smatch m;
  std::istringstream lines(list);
  for (std::string line; std::getline(lines, line);) {
    if (!std::regex_search(line, m, entry)) continue;
    const int pid = std::stoi(m[1]);
    if (pid != getpid() && kill(pid, 0) != 0) Shell("ip netns delete " + m[0].str());
  }
}

class SeveralHosts : public ProcessTest {
 protected:
  SeveralHosts() : ProcessTest("footfall_deploy_netns_") {}

  void SetUp() override {
    ProcessTest::SetUp();
    domain_ = 210;
    if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root (ip netns add); skipped";
    std::string why;
    if (Shell("ip -V", &why) != 0) GTEST_SKIP() << "iproute2's ip is not installed; skipped: " << why;
    RemoveStaleNamespaces();
    const std::string id = std::to_string(getpid());
    for (const char* host : {"a", "b", "c"}) ns_[host[0] - 'a'] = kPrefix + id + "-" + host;
    if (Shell("ip netns add " + ns_[0], &why) != 0) {
      GTEST_SKIP() << "network namespaces cannot be created here (ip netns add " << ns_[0] << ": " << why << "); skipped";
    }
    made_ = 1;
    // a: a bridge with 198.18.16.1; b and c: 198.18.16.2 and .3 on veth links to it.
    std::vector<std::string> setup = {
        "ip netns add " + ns_[1], "ip netns add " + ns_[2],
        "ip -n " + ns_[0] + " link set lo up", "ip -n " + ns_[1] + " link set lo up", "ip -n " + ns_[2] + " link set lo up",
        "ip -n " + ns_[0] + " link add fft16br type bridge", "ip -n " + ns_[0] + " addr add " + Address(0) + "/24 dev fft16br",
        "ip -n " + ns_[0] + " link set fft16br up"};
    for (int h = 1; h <= 2; ++h) {
      const std::string a_end = Link(h), host_end = "fft16" + std::string(1, 'a' + h);
      setup.push_back("ip -n " + ns_[0] + " link add " + a_end + " type veth peer name " + host_end + " netns " + ns_[h]);
      setup.push_back("ip -n " + ns_[0] + " link set " + a_end + " master fft16br up");
      setup.push_back("ip -n " + ns_[h] + " addr add " + Address(h) + "/24 dev " + host_end);
      setup.push_back("ip -n " + ns_[h] + " link set " + host_end + " up");
    }
    for (const auto& command : setup) {
      made_ = 3;
      ASSERT_EQ(Shell(command, &why), 0) << command << ": " << why;
    }
    // No settling wait: a process that starts before its link is up exits (its whitelisted address
    // is on no running interface, services/participant.h) and footfall-launch restarts it.
  }

  void TearDown() override {
    for (auto& host : launchers_) {
      if (host) host->Stop(SIGTERM);
    }
    launchers_ = {};
    for (int h = 0; h < made_; ++h) Shell("ip netns delete " + ns_[h]);
    CleanUp();
  }

  static std::string Address(int host) { return kSubnet + std::to_string(host + 1); }
  /// Host `h`'s link as seen from a (the bridge port): cut it to take h off the network.
  static std::string Link(int h) { return "fft16to" + std::string(1, 'a' + h); }

  /// footfall-launch `deployment` in host `h`'s namespace, with its address as the only interface.
  Process& Launch(int h, const std::string& deployment) {
    const std::string host = std::string(1, 'a' + h);
    std::vector<std::string> args{"/usr/bin/env", "ip", "netns", "exec", ns_[h], "env",
                                  "FOOTFALL_DOMAIN=" + Domain(),
                                  "FOOTFALL_INTERFACE=" + Address(h),
                                  "FOOTFALL_DISCOVERY_SERVER=" + Address(0),
                                  "FOOTFALL_HOST=fft16-" + host,
                                  "FOOTFALL_PLANNERS=1",
                                  "FOOTFALL_STATE=" + (dir_ / ("state-" + host)).string(),
                                  FOOTFALL_LAUNCH, std::string(FOOTFALL_DEPLOY_DIR) + "/hosts/" + deployment,
                                  "--stop-timeout", "5"};
    launchers_[h] = std::make_unique<Process>(args, dir_ / ("host-" + host + ".log"));
    return *launchers_[h];
  }

  /// `footfall plan` of the problem file at `problem` on host a; its exit status (-1: no answer within the timeout).
  std::unique_ptr<Process> Client(const std::string& problem, const std::string& out) {
    return std::make_unique<Process>(
        std::vector<std::string>{"/usr/bin/env", "ip", "netns", "exec", ns_[0], "env", "FOOTFALL_DOMAIN=" + Domain(),
                                 "FOOTFALL_PROFILE=discovery-server", "FOOTFALL_INTERFACE=" + Address(0),
                                 "FOOTFALL_DISCOVERY_SERVER=" + Address(0), FOOTFALL_CLIENT, "plan", "--problem",
                                 problem, "--out", (dir_ / out).string(),
                                 "--timeout", "60", "--quiet"},
        dir_ / (out + ".log"));
  }
  static int ExitOf(Process& p, std::chrono::milliseconds timeout) {
    int status = 0;
    if (!p.Wait(timeout, &status)) return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

  /// The pid host h's launcher last reported for `name`.
  int PidOf(int h, const std::string& name) const {
    const std::string log = launchers_[h]->Log();
    const std::regex started(name + ": started pid ([0-9]+)");
    int pid = -1;
    for (auto it = std::sregex_iterator(log.begin(), log.end(), started); it != std::sregex_iterator(); ++it)
      pid = std::stoi((*it)[1]);
    return pid;
  }

  std::array<std::string, 3> ns_;
  int made_ = 0;  ///< namespaces to delete
  std::array<std::unique_ptr<Process>, 3> launchers_;
};

TEST_F(SeveralHosts, PlannersOnOtherHostsLinkCutAndDiscoveryServerRestart) {
  Process& a = Launch(0, "gateway-host.yaml");
  ASSERT_TRUE(a.WaitForLog("gateway ready on domain " + Domain(), 20s)) << a.Log();
  Process& b = Launch(1, "planner-host.yaml");
  Process& c = Launch(2, "planner-host.yaml");
  ASSERT_TRUE(a.WaitForLog("worker fft16-b-planner-1 joined", 20s)) << a.Log() << b.Log();
  ASSERT_TRUE(a.WaitForLog("worker fft16-c-planner-1 joined", 20s)) << a.Log() << c.Log();

  // A request submitted on a is solved on b and c (a has no planner).
  auto first = Client(FOOTFALL_EXAMPLES "/ball_throw.yaml", "first.json");
  ASSERT_EQ(ExitOf(*first, 60s), 0) << first->Log() << a.Log();
  EXPECT_TRUE(fs::exists(dir_ / "first.json"));
  const std::string after_first = a.Log();
  EXPECT_GT(CountOf(after_first, "from fft16-b-planner-1:") + CountOf(after_first, "from fft16-c-planner-1:"), 0)
      << after_first;

  // Every UDP socket on every host is bound to the host's own address (the profile's whitelist).
  for (int h = 0; h <= 2; ++h) {
    std::string sockets;
    ASSERT_EQ(Shell("ip netns exec " + ns_[h] + " ss -Huan", &sockets), 0) << sockets;
    std::istringstream lines(sockets);
    int bound = 0;
    for (std::string line; std::getline(lines, line);) {
      std::istringstream fields(line);
      std::string state, recv, send, local;
      fields >> state >> recv >> send >> local;
      // Its address, or the discovery multicast group (joined on the whitelisted interface only).
      const bool own = local.rfind(Address(h) + ":", 0) == 0 || local.rfind("239.255.0.1:", 0) == 0;
      EXPECT_TRUE(own) << "host " << h << " socket on " << local << "\n" << sockets;
      ++bound;
    }
    EXPECT_GT(bound, 0) << sockets;
  }

  // c's link is cut while it solves a job of the second request: the job is requeued, b answers.
  const int assigned_to_c = CountOf(a.Log(), "-> fft16-c-planner-1 ");
  auto second = Client(FOOTFALL_FIXTURES "/hopper_hop_euler.yaml", "second.json");
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (CountOf(a.Log(), "-> fft16-c-planner-1 ") == assigned_to_c && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(20ms);
  ASSERT_GT(CountOf(a.Log(), "-> fft16-c-planner-1 "), assigned_to_c) << a.Log();
  std::string why;
  ASSERT_EQ(Shell("ip -n " + ns_[0] + " link set " + Link(2) + " down", &why), 0) << why;
  const auto cut = std::chrono::steady_clock::now();
  ASSERT_EQ(ExitOf(*second, 90s), 0) << second->Log() << a.Log();
  std::printf("[ measured ] second request answered %.1f s after c's link was cut\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - cut).count());
  EXPECT_NE(a.Log().find("requeued (its worker is gone)"), std::string::npos) << a.Log();

  // The discovery server is killed; footfall-launch restarts it; a new client finds the gateway
  // through it, and c, back on the network, joins again.
  const int server = PidOf(0, "discovery-server");
  ASSERT_GT(server, 0) << a.Log();
  const auto killed = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(-server, SIGKILL), 0);
  const auto restarted_by = std::chrono::steady_clock::now() + 10s;
  while (CountOf(a.Log(), "discovery-server: started pid") < 2 && std::chrono::steady_clock::now() < restarted_by)
    std::this_thread::sleep_for(20ms);
  ASSERT_EQ(CountOf(a.Log(), "discovery-server: started pid"), 2) << a.Log();
  auto third = Client(FOOTFALL_EXAMPLES "/ball_throw.yaml", "third.json");
  ASSERT_EQ(ExitOf(*third, 30s), 0) << third->Log() << a.Log();
  std::printf("[ measured ] a new client answered %.1f s after the discovery server was killed\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count());
  const int joined = CountOf(a.Log(), "worker fft16-c-planner-1 joined");
  ASSERT_EQ(Shell("ip -n " + ns_[0] + " link set " + Link(2) + " up", &why), 0) << why;
  const auto rejoin_by = std::chrono::steady_clock::now() + 20s;
  while (CountOf(a.Log(), "worker fft16-c-planner-1 joined") == joined && std::chrono::steady_clock::now() < rejoin_by)
    std::this_thread::sleep_for(50ms);
  EXPECT_GT(CountOf(a.Log(), "worker fft16-c-planner-1 joined"), joined) << a.Log() << c.Log();

  // Every host stops cleanly: c's planner waits up to 3 s for its last samples' acknowledgments
  // (planners/worker/main.cc), within the 5 s stop timeout.
  for (int h = 0; h < 3; ++h) EXPECT_EQ(launchers_[h]->Stop(SIGTERM), 0) << launchers_[h]->Log();
}

}  // namespace
