#pragma once
// The footfall-library subcommands. Each returns the process exit code; bad input is thrown
// as InputError (main prints it as one line and exits with 2).
#include <stdexcept>
#include <string>

#include "footfall/referee/referee.h"

namespace footfall::library_tool {

/// Bad input (file or field named in the message): exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BuildArgs {
  std::string family, library, strategy;
  int jobs = 2;
  double time_limit = 0.0;  ///< > 0: overrides the NLP time limit per stage (s)
  bool quiet = false;
  /// Add a valid plan only if the MuJoCo referee (footfall_referee, docs/referee.md) passes it, as
  /// the warm-start service does (issue 11 item 5: the library only grows from plans that pass).
  bool requires_referee = true;
  referee::RefereeOptions referee;
};
/// 0: every problem gave a valid plan (that passes the referee, when required); 1: some did not (the
/// library is still saved); 130: interrupted.
int RunBuild(const BuildArgs& args);

struct StatsArgs {
  std::string library;
};
int RunStats(const StatsArgs& args);

struct QueryArgs {
  std::string library, problem, out_dir;
  int k = 3;
  bool blend = true;
  bool record_use = false;  ///< save the library back with the use counters of the returned entries
};
/// 0: candidates produced; 1: none (e.g. no entry of the problem's signature).
int RunQuery(const QueryArgs& args);


}  // namespace footfall::library_tool

namespace footfall::warmstart {
class TrajectoryLibrary;
}
namespace footfall::library_tool {
/// Loads a library that must exist; missing or corrupt is an InputError naming the file.
warmstart::TrajectoryLibrary LoadExistingLibrary(const std::string& path);
}  // namespace footfall::library_tool
