#pragma once
// A GoogleTest fixture for tests that run real processes: a fresh directory named after the test
// (kept when the test fails, for its logs) and the Fast DDS shared-memory ports of its domain
// removed afterwards (shm_cleanup.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "process.h"  // ReadText
#include "shm_cleanup.h"

namespace footfall::testing_support {

class ProcessTest : public ::testing::Test {
 protected:
  explicit ProcessTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() / (prefix_ + std::string(info->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  /// Call after the fixture's processes are stopped.
  void CleanUp() {
    RemoveDomainPortFiles(domain_);
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  std::string Domain() const { return std::to_string(domain_); }

  int domain_ = 0;
  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace footfall::testing_support
