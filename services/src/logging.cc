#include "footfall/services/logging.h"

#include <fastdds/dds/log/Log.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace footfall::services {

namespace {

namespace fdds = eprosima::fastdds::dds;

/// Forwards Fast DDS log entries to an spdlog logger (called on Fast DDS's logging thread).
class SpdlogConsumer final : public fdds::LogConsumer {
 public:
  explicit SpdlogConsumer(std::shared_ptr<spdlog::logger> logger) : logger_(std::move(logger)) {}
  void Consume(const fdds::Log::Entry& entry) override {
    const spdlog::level::level_enum level = entry.kind == fdds::Log::Error     ? spdlog::level::err
                                            : entry.kind == fdds::Log::Warning ? spdlog::level::warn
                                                                               : spdlog::level::debug;
    logger_->log(level, "[fastdds {}] {}", entry.context.category ? entry.context.category : "", entry.message);
  }

 private:
  std::shared_ptr<spdlog::logger> logger_;  // kept alive for Fast DDS's logging thread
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

void TracePoint(const char* event, const std::string& id) {
  if (!spdlog::should_log(spdlog::level::trace)) return;
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch());
  spdlog::trace("trace {} {} {}", event, id, static_cast<long long>(ns.count()));
}

}  // namespace footfall::services
