// Process-level tuning (services/tuning.h): the CPU list parser, CPU affinity, and the heap
// reserve, whose point (no page faults when handling samples) is counted with getrusage.
#include "footfall/services/tuning.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "process.h"

namespace {

using footfall::services::ParseCpuList;
using footfall::services::PinToCpus;
using footfall::services::ReserveHeap;

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

/// Minor faults while allocating and touching `n` blocks of 4 kB (kept until the end, as a
/// gateway keeps a request's state), the way a service grows its heap.
long FaultsOfFreshBlocks(int n) {
  std::vector<char*> blocks;
  const long before = MinorFaults();
  for (int i = 0; i < n; ++i) {
    blocks.push_back(static_cast<char*>(std::malloc(4000)));
    std::memset(blocks.back(), 1, 4000);
  }
  const long faults = MinorFaults() - before;
  for (char* b : blocks) std::free(b);
  return faults;
}

TEST(CpuList, ParsesNumbersAndRanges) {
  EXPECT_EQ(ParseCpuList("0,2-3"), (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(ParseCpuList("1"), (std::vector<int>{1}));
  EXPECT_TRUE(ParseCpuList("").empty());
}

TEST(CpuList, BadPartsAreNamed) {
  for (const char* bad : {"x", "3-1", "1,,2", "-1", "1-", "2x", "1,", ",1", " 1", "+1", "1- 2", "99999"}) {
    try {
      (void)ParseCpuList(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("CPU list '") + bad + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(CpuAffinity, PinsTheThreadAndRefusesAMissingCpu) {
  cpu_set_t set;
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  int allowed = 0;  // the first CPU this test may run on (not necessarily 0)
  while (!CPU_ISSET(allowed, &set)) ++allowed;
  PinToCpus({allowed});
  ASSERT_EQ(sched_getaffinity(0, sizeof(set), &set), 0);
  EXPECT_EQ(CPU_COUNT(&set), 1);
  EXPECT_TRUE(CPU_ISSET(allowed, &set));
  try {
    PinToCpus({1000});
    ADD_FAILURE() << "CPU 1000 was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CPUs 1000"), std::string::npos) << e.what();
  }
}

// The control: without a reserve, a growing heap faults in about a page per 4 kB block (so the
// next test can fail).
TEST(HeapReserve, WithoutItFreshBlocksFaultPages) { EXPECT_GT(FaultsOfFreshBlocks(2000), 1000); }

TEST(HeapReserve, FreshBlocksComeFromTouchedPages) {
  ReserveHeap(size_t{16} << 20);
  EXPECT_LT(FaultsOfFreshBlocks(2000), 50);  // 8 MB of new blocks, inside the 16 MiB reserve
}

// The process stops before it creates a participant (no DDS traffic on the default domain).
TEST(ProcessTuning, AProcessRefusedItsCpuListExitsNamingTheFlag) {
  const auto log = std::filesystem::temp_directory_path() / "footfall_tuning_test_echo.log";
  footfall::testing_support::Process echo({FOOTFALL_DDS_ECHO, "--cpus", "1000"}, log);
  ASSERT_TRUE(echo.Wait(std::chrono::seconds(10))) << "still running: --cpus 1000 was accepted";
  EXPECT_EQ(echo.Wait(), 2);
  EXPECT_NE(echo.Log().find("--cpus 1000"), std::string::npos) << echo.Log();
}

}  // namespace
