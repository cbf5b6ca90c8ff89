// The non-DDS services every process shares: shutdown signals, common options, logging levels.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <future>
#include <optional>
#include <thread>

#include "footfall/services/logging.h"
#include "footfall/services/options.h"
#include "options_test_util.h"
#include "footfall/services/signals.h"

namespace footfall::services {
namespace {

using namespace std::chrono_literals;

using test_support::Parse;
using test_support::ScopedEnv;

// One test for the whole signal sequence: the flag is process-wide and a second signal would
// terminate the test binary.
TEST(SignalsTest, SigtermRequestsShutdownAndWakesWaiters) {
  InstallShutdownHandlers();
  InstallShutdownHandlers();  // idempotent
  EXPECT_FALSE(ShutdownRequested());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(WaitForShutdown(50ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 45ms);

  auto waiter = std::async(std::launch::async, [] { return WaitForShutdown(10s); });
  std::this_thread::sleep_for(50ms);
  const auto raised = std::chrono::steady_clock::now();
  ASSERT_EQ(std::raise(SIGTERM), 0);
  ASSERT_EQ(waiter.wait_for(2s), std::future_status::ready) << "the waiting thread did not wake";
  EXPECT_TRUE(waiter.get());
  EXPECT_LT(std::chrono::steady_clock::now() - raised, 1s);
  EXPECT_TRUE(ShutdownRequested());
  EXPECT_EQ(ShutdownSignal(), SIGTERM);
  EXPECT_TRUE(WaitForShutdown(0ms));  // stays requested for later waiters
}

TEST(OptionsTest, CommonFlagsParse) {
  ScopedEnv no_domain("FOOTFALL_DOMAIN", nullptr);
  const CommonOptions o = Parse({"--domain", "7", "--profile-name", "fast", "--log-level", "debug"});
  EXPECT_EQ(o.domain, 7);
  EXPECT_EQ(o.profile_name, "fast");
  EXPECT_EQ(o.log_level, "debug");
  EXPECT_TRUE(o.profile_file.empty());
  const ParticipantOptions p = o.ToParticipantOptions("worker", Role::kPlanner);
  EXPECT_EQ(p.domain_id, 7);
  EXPECT_EQ(p.profile_name, "fast");
  EXPECT_EQ(p.name, "worker");
  EXPECT_EQ(Parse({}).domain, 0);
  EXPECT_EQ(Parse({}).log_level, "info");
}

TEST(OptionsTest, DomainEnvironmentIsTheDefaultAndTheFlagWins) {
  ScopedEnv domain("FOOTFALL_DOMAIN", "12");
  EXPECT_EQ(Parse({}).domain, 12);
  EXPECT_EQ(Parse({"--domain", "3"}).domain, 3);
}

TEST(OptionsTest, BadValuesAreRejected) {
  ScopedEnv no_domain("FOOTFALL_DOMAIN", nullptr);
  EXPECT_THROW(Parse({"--domain", "500"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--log-level", "verbose"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--profile", "/nonexistent/footfall_profiles.xml"}), CLI::ValidationError);
}

TEST(LoggingTest, EnvironmentOverridesTheFlag) {
  {
    ScopedEnv none(kLogLevelEnv, nullptr);
    EXPECT_EQ(EffectiveLogLevel("warn"), "warn");
    EXPECT_EQ(SetupLogging("footfall-test", "warn"), spdlog::level::warn);
    EXPECT_EQ(spdlog::default_logger()->name(), "footfall-test");
  }
  {
    ScopedEnv env(kLogLevelEnv, "debug");
    EXPECT_EQ(EffectiveLogLevel("warn"), "debug");
    EXPECT_EQ(SetupLogging("footfall-test", "warn"), spdlog::level::debug);
    EXPECT_EQ(spdlog::get_level(), spdlog::level::debug);
  }
  {
    ScopedEnv empty(kLogLevelEnv, "");
    EXPECT_EQ(EffectiveLogLevel("error"), "error");
  }
}

TEST(LoggingTest, UnknownLevelNamesItsSource) {
  try {
    ScopedEnv env(kLogLevelEnv, "loud");
    SetupLogging("footfall-test", "info");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("loud"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(kLogLevelEnv), std::string::npos) << e.what();
  }
  EXPECT_EQ(ParseLogLevel("trace"), spdlog::level::trace);
  EXPECT_EQ(ParseLogLevel("off"), spdlog::level::off);
  EXPECT_THROW(ParseLogLevel("warning"), std::invalid_argument);
}

// FOOTFALL_TRACE is read once, at the first trace point of the process: this is the only test
// here that records one.
TEST(LoggingTest, TracePointsAreKeptUntilFlushed) {
  setenv(kTraceEnv, "1", 1);
  TracePoint("test_event", "job-7");
  testing::internal::CaptureStderr();
  FlushTrace();
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.rfind("trace test_event job-7 ", 0), 0u) << out;
  testing::internal::CaptureStderr();
  FlushTrace();  // flushed points are gone
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

}  // namespace
}  // namespace footfall::services
