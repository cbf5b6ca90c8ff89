#include "footfall/services/logging.h"

#include <fastdds/dds/log/Log.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace footfall::services {

namespace {

namespace fdds = eprosima::fastdds::dds;

/// Forwards Fast DDS log entries to an spdlog logger (called on Fast DDS's logging thread).
class SpdlogConsumer final : public fdds::LogConsumer {
 public:
  explicit SpdlogConsumer(std::shared_ptr<spdlog::logger> logger) : logger_(std::move(logger)) {}
  void Consume(const fdds::Log::Entry& entry) override {
    spdlog::level::level_enum level = entry.kind == fdds::Log::Error     ? spdlog::level::err
                                      : entry.kind == fdds::Log::Warning ? spdlog::level::warn
                                                                         : spdlog::level::debug;
    // Fast DDS 2.9's shared-memory transport zeroes its new segment through one buffer as large as
    // the segment, then frees it; the first send of the process recycles that buffer through the
    // path that reclaims buffers from a full segment, which logs this warning whatever the segment
    // size (measured: once per process from 512 KiB to 16 MiB, docs/deployment.md). The first one is
    // that, not a full segment: debug. Any later one is a real overflow and stays a warning.
    if (entry.message.rfind(kSharedMemoryInvalidated, 0) == 0 && !first_invalidation_seen_.exchange(true)) {
      level = spdlog::level::debug;
    }
    logger_->log(level, "[fastdds {}] {}", entry.context.category ? entry.context.category : "", entry.message);
  }

 private:
  static constexpr const char* kSharedMemoryInvalidated = "Buffer is being invalidated";
  std::shared_ptr<spdlog::logger> logger_;  // kept alive for Fast DDS's logging thread
  std::atomic<bool> first_invalidation_seen_{false};
};

}  // namespace

const std::vector<std::string>& LogLevelNames() {
  static const std::vector<std::string> names = {"trace", "debug", "info", "warn", "error", "critical", "off"};
  return names;
}

spdlog::level::level_enum ParseLogLevel(const std::string& text) {
  const auto& names = LogLevelNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == text) return static_cast<spdlog::level::level_enum>(i);  // same order as spdlog's enum
  std::string list;
  for (const auto& name : names) list += (list.empty() ? "" : " | ") + name;
  throw std::invalid_argument("log level '" + text + "' is not one of " + list);
}

std::string EffectiveLogLevel(const std::string& flag_level) {
  const char* env = std::getenv(kLogLevelEnv);
  return env != nullptr && *env != '\0' ? std::string(env) : flag_level;
}

spdlog::level::level_enum SetupLogging(const std::string& process_name, const std::string& flag_level) {
  const std::string text = EffectiveLogLevel(flag_level);
  spdlog::level::level_enum level;
  try {
    level = ParseLogLevel(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(text == flag_level ? "--log-level: " : std::string(kLogLevelEnv) + ": ") +
                                e.what());
  }
  auto logger = std::make_shared<spdlog::logger>(process_name, std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %n[%P] %^%l%$: %v");
  logger->set_level(level);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);

  fdds::Log::ClearConsumers();
  fdds::Log::RegisterConsumer(std::make_unique<SpdlogConsumer>(logger));
  fdds::Log::SetVerbosity(level <= spdlog::level::debug ? fdds::Log::Info : fdds::Log::Warning);
  return level;
}

namespace {

struct TraceStamp {
  const char* event;
  std::string id;
  long long unix_ns;
};

/// The trace points of this process, kept in memory: writing each to the log as it happens cost
/// more than some of the hand-overs it timed (a write(2) on unbuffered stderr per point).
struct TraceBuffer {
  static constexpr size_t kMaxStamps = size_t{1} << 20;  // ~100k requests; then new points are dropped
  std::mutex mutex;
  std::vector<TraceStamp> stamps;
  size_t dropped = 0;
};

TraceBuffer* ActiveTrace() {
  static TraceBuffer* const buffer = [] {
    const char* env = std::getenv(kTraceEnv);
    if (env == nullptr || *env == '\0' || std::string(env) == "0") return static_cast<TraceBuffer*>(nullptr);
    auto* b = new TraceBuffer;  // never freed: atexit may run after static destructors
    b->stamps.reserve(1 << 14);
    std::atexit(FlushTrace);
    return b;
  }();
  return buffer;
}

}  // namespace

void TracePoint(const char* event, const std::string& id) {
  TraceBuffer* trace = ActiveTrace();
  if (trace == nullptr) return;
  const auto unix_ns = static_cast<long long>(UnixNanoseconds());
  std::lock_guard<std::mutex> lock(trace->mutex);
  if (trace->stamps.size() >= TraceBuffer::kMaxStamps) {
    ++trace->dropped;  // bounded memory in a long-running process
    return;
  }
  trace->stamps.push_back({event, id, unix_ns});
}

void FlushTrace() {
  TraceBuffer* trace = ActiveTrace();
  if (trace == nullptr) return;
  std::lock_guard<std::mutex> lock(trace->mutex);
  std::string out;
  for (const auto& s : trace->stamps) {
    out.append("trace ").append(s.event).append(" ").append(s.id).append(" ");
    out.append(std::to_string(s.unix_ns)).append("\n");
  }
  if (trace->dropped > 0) out.append("trace: ").append(std::to_string(trace->dropped)).append(" points dropped (buffer full)\n");
  trace->stamps.clear();
  trace->dropped = 0;
  std::fwrite(out.data(), 1, out.size(), stderr);
  std::fflush(stderr);
}

}  // namespace footfall::services
