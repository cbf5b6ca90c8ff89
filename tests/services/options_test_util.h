#pragma once
/// @file options_test_util.h
/// @brief What the services' option tests share: a scoped environment variable and the common
/// options parsed from a command line.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "footfall/services/options.h"

namespace footfall::services::test_support {

/// Sets (or unsets, for nullptr) an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? ::setenv(name, value, 1) : ::unsetenv(name);
  }
  ~ScopedEnv() { old_ ? ::setenv(name_, old_->c_str(), 1) : ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

/// The common options (AddCommonOptions) parsed from `args`, as a service's main parses them.
inline CommonOptions Parse(const std::vector<std::string>& args) {
  CLI::App app{"test"};
  CommonOptions options;
  AddCommonOptions(app, options);
  std::vector<const char*> argv{"test"};
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return options;
}

}  // namespace footfall::services::test_support
