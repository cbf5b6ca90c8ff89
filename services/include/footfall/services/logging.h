#pragma once
/// @file logging.h
/// @brief spdlog for a Footfall process: one logger named after the process, writing to stderr
///        (stdout stays free for a process's real output), and Fast DDS's own log routed into it.
///
/// The level comes from --log-level unless the environment variable FOOTFALL_LOG_LEVEL is set and
/// not empty: the environment overrides the flag, so the verbosity of a deployed process (whose
/// command line lives in a script) can be raised without editing the script.

#include <spdlog/spdlog.h>

#include <chrono>
#include <string>
#include <vector>

namespace footfall::services {

inline constexpr const char* kLogLevelEnv = "FOOTFALL_LOG_LEVEL";

/// The accepted level names: trace debug info warn error critical off.
const std::vector<std::string>& LogLevelNames();

/// @throws std::invalid_argument naming the text if it is not one of LogLevelNames().
spdlog::level::level_enum ParseLogLevel(const std::string& text);

/// FOOTFALL_LOG_LEVEL if set and not empty, else `flag_level`.
std::string EffectiveLogLevel(const std::string& flag_level);

/// Makes a stderr logger named `process_name` the default spdlog logger at the effective level, and
/// sends Fast DDS's errors and warnings (its info too at debug/trace) through it instead of stdout.
/// @return the effective level.
/// @throws std::invalid_argument if the effective level is not a known name (says where it came from).
spdlog::level::level_enum SetupLogging(const std::string& process_name, const std::string& flag_level = "info");

/// Wall-clock nanoseconds since the Unix epoch: the clock of the trace points and of the samples'
/// *_unix_ns fields, so that stamps from the processes of one host compare.
inline unsigned long long UnixNanoseconds() {
  return static_cast<unsigned long long>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

/// Environment variable that turns on the pipeline's trace points (any value but empty or "0").
inline constexpr const char* kTraceEnv = "FOOTFALL_TRACE";

/// A pipeline timing point "<event> <id> <unix ns>" (wall clock, so the stamps of the processes of
/// one host compare), recorded only when FOOTFALL_TRACE is set. Kept in memory and written to stderr
/// at exit (FlushTrace) as lines "trace <event> <id> <unix ns>", so tracing adds no I/O to the
/// paths it times. bench/pipeline_bench.cc turns them into the per-stage breakdown.
void TracePoint(const char* event, const std::string& id);

/// Writes the recorded trace points to stderr and clears them (also run at exit).
void FlushTrace();

}  // namespace footfall::services
