// What another client or vendor sees of the pipeline (issue 13 item 10), on real footfall-gateway,
// footfall-planner and footfall processes over real Fast DDS: a client's cancel stops its jobs,
// an ErrorReport reaches a client that joined after it was written, and a Cyclone DDS program
// (tests/cyclone, built when Cyclone DDS is installed) reads a BestPlan and has its PlanRequest
// solved. Each test on its own domain (163..).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <thread>

#include "footfall/cito/plan/plan.h"
#include "footfall/services/topics.h"
#include "process.h"
#include "process_test_fixture.h"
#include "test_files.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace std::chrono_literals;

namespace {
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;
using footfall::testing_support::ReadText;

using footfall::testing_support::Example;
using footfall::testing_support::Fixture;

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// This host's first IPv4 address other than loopback; empty if it has none.
std::string HostAddress() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return "";
  std::string found;
  for (ifaddrs* a = list; a != nullptr && found.empty(); a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {0};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->ifa_addr)->sin_addr, text, sizeof text);
    if (std::string(text).rfind("127.", 0) != 0) found = text;
  }
  freeifaddrs(list);
  return found;
}

/// Cyclone DDS 0.10's configuration to meet Fast DDS 2.9 on this host (docs/topics.md, "Other DDS
/// implementations"): Fast DDS announces the host's interface address, not 127.0.0.1, so Cyclone uses
/// that interface, unicast only (nothing leaves the host), and probes the discovery ports of
/// participant ids up to 60 (Fast DDS uses ids above 8 once killed processes left ports behind).
std::string CycloneConfig(const std::string& address) {
  return "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"" + address +
         "\" multicast=\"false\"/></Interfaces><AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"" + address + "\"/></Peers></Discovery></Domain></CycloneDDS>";
}

class Interop : public ProcessTest {
 protected:
  Interop() : ProcessTest("footfall_interop_") {}
  void TearDown() override {
    planner_.reset();
    gateway_.reset();
    CleanUp();
  }
  void StartGateway(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{FOOTFALL_GATEWAY, "--domain", Domain(), "--verify", "off"};
    args.insert(args.end(), extra.begin(), extra.end());
    gateway_ = std::make_unique<Process>(args, dir_ / "gateway.log");
    ASSERT_TRUE(gateway_->WaitForLog("gateway ready", 10s)) << gateway_->Log();
  }
  void StartPlanner() {
    planner_ = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_PLANNER, "--domain", Domain(), "--id", "w1", "--heartbeat", "0.2"},
        dir_ / "w1.log");
    ASSERT_TRUE(gateway_->WaitForLog("worker w1 joined", 10s)) << gateway_->Log();
  }
  services::ParticipantOptions Raw() const {
    services::ParticipantOptions po;
    po.domain_id = domain_;
    po.name = "interop test participant";
    return po;
  }
  /// The id of the first request the gateway accepted (from its log "request <id> (<problem>)").
  std::string FirstRequestId() const {
    std::smatch m;
    const std::string log = gateway_->Log();
    return std::regex_search(log, m, std::regex("request (\\S+) \\(")) ? m[1].str() : "";
  }

  std::unique_ptr<Process> gateway_, planner_;
};

}  // namespace

// Ctrl-C on `footfall plan` cancels its request: the client writes a CancelRequest, the gateway
// ends the request (RequestDone DONE_CANCELLED) and the planner stops the running job at once,
// instead of solving on for half a minute (hopper_platform with fb takes ~33 s). A CancelRequest
// from another participant, even with the right ids, is refused.
TEST_F(Interop, InterruptedClientCancelsItsJobs) {
  domain_ = 163;
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  ASSERT_NO_FATAL_FAILURE(StartPlanner());
  Process client({FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem", Fixture("hopper_platform_euler.yaml"),
                  "--strategies", "fb", "--out", (dir_ / "plan.json").string(), "--timeout", "120", "--quiet"},
                 dir_ / "client.log");
  ASSERT_TRUE(planner_->WaitForLog("received", 20s)) << planner_->Log() << gateway_->Log();
  const std::string request_id = FirstRequestId();
  ASSERT_FALSE(request_id.empty()) << gateway_->Log();

  {  // a forged cancel from a participant that did not submit the request
    services::Participant raw(Raw());
    auto cancel = services::MakeWriter<msg::CancelRequest>(raw);
    ASSERT_TRUE(cancel->WaitForMatch(10s));
    msg::CancelRequest c;
    c.request_id(request_id);
    c.schema_version(msg::CURRENT_SCHEMA_VERSION);
    c.client_id(request_id.substr(0, request_id.rfind('-')));  // the client's id: <host>-<pid>
    ASSERT_TRUE(cancel->Write(c));
    EXPECT_TRUE(gateway_->WaitForLog("cancel of " + request_id + " refused", 5s)) << gateway_->Log();
  }
  EXPECT_EQ(planner_->Log().find("cancelling job"), std::string::npos) << planner_->Log();

  const auto t0 = std::chrono::steady_clock::now();
  client.Signal(SIGINT);
  ASSERT_TRUE(planner_->WaitForLog("request " + request_id + " is done: cancelling job", 10s))
      << planner_->Log() << gateway_->Log();
  const double to_planner = SecondsSince(t0);
  int status = 0;
  ASSERT_TRUE(client.Wait(10s, &status)) << client.Log();
  EXPECT_EQ(client.Wait(), 1);
  EXPECT_NE(client.Log().find("request " + request_id + " cancelled"), std::string::npos) << client.Log();
  EXPECT_NE(gateway_->Log().find("request " + request_id + " done: cancelled by the client"), std::string::npos)
      << gateway_->Log();
  EXPECT_LT(to_planner, 3.0);
  std::printf("SIGINT to the planner cancelling its job: %.3f s\n", to_planner);
}

// A request rejected at once (a schema version the gateway does not speak) is answered by an
// ErrorReport before the client's error reader has matched: a reader that joins afterwards still
// gets it (transient-local), until the gateway releases the request (--forget-after); a reader that
// joins after that gets nothing.
TEST_F(Interop, ErrorReportReachesAClientThatJoinedLate) {
  domain_ = 164;
  ASSERT_NO_FATAL_FAILURE(StartGateway({"--forget-after", "3"}));
  services::Participant raw(Raw());
  auto requests = services::MakeWriter<msg::PlanRequest>(raw);
  ASSERT_TRUE(requests->WaitForMatch(10s));
  msg::PlanRequest r;
  r.request_id("late-joiner-1");
  r.schema_version(999);
  r.client_id("late-joiner");
  r.problem_yaml(ReadText(Example("ball_throw.yaml")));
  for (int i = 0; i < 10 && !gateway_->WaitForLog("request 'late-joiner-1' rejected", 500ms); ++i)
    ASSERT_TRUE(requests->Write(r));  // (the first sample after discovery can be lost)
  ASSERT_TRUE(gateway_->WaitForLog("request 'late-joiner-1' rejected", 1s)) << gateway_->Log();

  auto read_errors = [&](std::chrono::milliseconds wait) {
    std::mutex m;
    std::vector<msg::ErrorReport> got;
    auto reader = services::MakeReader<msg::ErrorReport>(raw, {.on_sample = [&](const msg::ErrorReport& e, const auto&) {
                                                              std::lock_guard<std::mutex> lock(m);
                                                              got.push_back(e);
                                                            }});
    EXPECT_TRUE(reader->WaitForMatch(5s));
    std::this_thread::sleep_for(wait);
    reader.reset();
    return got;
  };
  const auto late = read_errors(1s);
  ASSERT_EQ(late.size(), 1u) << gateway_->Log();
  EXPECT_EQ(late[0].request_id(), "late-joiner-1");
  EXPECT_EQ(late[0].field(), "schema_version");
  ASSERT_TRUE(gateway_->WaitForLog("request late-joiner-1 forgotten", 10s)) << gateway_->Log();
  EXPECT_TRUE(read_errors(1s).empty()) << "the error instance was not released with the request";
}

// A client written against Cyclone DDS's C API (tests/cyclone, types from idl/footfall.idl by
// Cyclone's idlc) submits a PlanRequest: the Fast DDS pipeline solves it, and the BestPlan that
// reaches Cyclone is the one a Fast DDS reader gets, byte for byte.
TEST_F(Interop, CycloneClientsRequestIsSolvedAndItsBestPlanArrivesIntact) {
#ifndef FOOTFALL_CYCLONE_CLIENT
  GTEST_SKIP() << "Cyclone DDS was not found when the build was configured (Debian cyclonedds-dev and "
                  "cyclonedds-tools; deploy/bootstrap.sh installs them): no second vendor to test against";
#else
  const std::string address = HostAddress();
  if (address.empty()) GTEST_SKIP() << "this host has no IPv4 interface but loopback, which Fast DDS does not announce";
  domain_ = 165;
  ASSERT_NO_FATAL_FAILURE(StartGateway());
  ASSERT_NO_FATAL_FAILURE(StartPlanner());
  services::Participant raw(Raw());
  std::mutex m;
  std::optional<msg::BestPlan> fast_copy;
  auto best = services::MakeReader<msg::BestPlan>(raw, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
                                                      std::lock_guard<std::mutex> lock(m);
                                                      if (b.request_id() == "cyclone-1" && b.final_plan()) fast_copy = b;
                                                    }});
  const fs::path config = dir_ / "cyclone.xml";
  std::ofstream(config) << CycloneConfig(address);
  const auto t0 = std::chrono::steady_clock::now();
  // Through env(1): no setenv while Fast DDS's threads run in this process.
  Process cyclone({"/usr/bin/env", "CYCLONEDDS_URI=file://" + config.string(), FOOTFALL_CYCLONE_CLIENT, Domain(), "cyclone-1", Example("ball_throw.yaml"),
                   (dir_ / "cyclone_plan.json").string(), "60"},
                  dir_ / "cyclone.log");
  ASSERT_EQ(cyclone.Wait(), 0) << cyclone.Log() << gateway_->Log();
  std::printf("Cyclone client: request to final best plan and RequestDone in %.2f s\n", SecondsSince(t0));
  const std::string out = cyclone.Log();
  EXPECT_NE(out.find("request_done reason=" + std::to_string(msg::DONE_ALL_FINISHED) + " jobs=1/1"), std::string::npos)
      << out;
  EXPECT_NE(gateway_->Log().find("request cyclone-1 done"), std::string::npos) << gateway_->Log();

  std::unique_lock<std::mutex> lock(m);
  for (int i = 0; i < 100 && !fast_copy; ++i) {
    lock.unlock();
    std::this_thread::sleep_for(50ms);
    lock.lock();
  }
  ASSERT_TRUE(fast_copy) << "no final BestPlan reached the Fast DDS reader";
  const std::string via_cyclone = ReadText(dir_ / "cyclone_plan.json");
  std::printf("BestPlan plan_json through Cyclone: %zu bytes\n", via_cyclone.size());
  EXPECT_EQ(via_cyclone.size(), fast_copy->plan_json().size());
  EXPECT_TRUE(via_cyclone == fast_copy->plan_json()) << "plan_json differs between the vendors";
  std::smatch cost;
  ASSERT_TRUE(std::regex_search(out, cost, std::regex("cost=(\\S+)"))) << out;
  EXPECT_EQ(std::strtod(cost[1].str().c_str(), nullptr), fast_copy->cost());  // %.17g: every bit
  const cito::Plan plan = cito::PlanFromJson(via_cyclone);
  // BestPlan.cost is the gateway's recomputed cost of the trajectory (TrajectoryCost), not the
  // plan's claim; the two agree to the solver's regularization terms.
  EXPECT_NEAR(plan.cost, fast_copy->cost(), 1e-2 * std::abs(plan.cost));
  EXPECT_FALSE(plan.trajectory.empty());
  lock.unlock();
  best.reset();
#endif
}
