// footfall-record: records Footfall's topics of a domain to MCAP until SIGINT/SIGTERM (docs/logs.md).
#include <CLI/CLI.hpp>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>

#include "footfall/logs/recorder.h"
#include "footfall/services/options.h"
#include "footfall/services/signals.h"
#include "tool_main.h"

using namespace footfall;

int main(int argc, char** argv) {
  CLI::App app{"footfall-record: records the Footfall topics of a DDS domain to an MCAP file"};
  services::CommonOptions common;
  services::AddCommonOptions(app, common);
  logs::RecorderOptions options;
  bool zstd = false;
  app.add_option("--out", options.out, "MCAP file to write (with splitting: NAME_0.mcap, NAME_1.mcap, ...)")->required();
  app.add_option("--topics", options.filter.topics, "record only topics matching one of these regular expressions");
  app.add_option("--exclude", options.filter.exclude, "do not record topics matching one of these regular expressions");
  app.add_flag("--zstd", zstd, "compress chunks with zstd");
  app.add_option("--split-size", options.split_size, "start a new file after this many bytes");
  app.add_option("--split-duration", options.split_duration_s, "start a new file after this many seconds of messages");
  app.add_option("--chunk-size", options.chunk_size, "uncompressed bytes per chunk")->check(CLI::Range(1024, 256 << 20));
  app.add_option("--chunk-interval", options.chunk_interval_s, "write an open chunk out after this many seconds")
      ->check(CLI::Range(0.01, 3600.0));
  CLI11_PARSE(app, argc, argv);
  if (zstd) options.compression = "zstd";
  if (!services::StartProcess("footfall-record", common)) return 2;
  return logs::RunTool("footfall-record", 1, [&] {
    options.filter.Check();
    services::Participant participant(common.ToParticipantOptions("footfall-record", services::Role::kNone));
    logs::Recorder recorder(participant, options);
    spdlog::info("recording {} topic(s) of domain {} to {}", recorder.topics().size(), common.domain, options.out);
    while (!services::WaitForShutdown(std::chrono::seconds(1))) {
    }
    recorder.Stop();
    const auto stats = recorder.stats();
    spdlog::info("recorded {} message(s), {} payload bytes, in {} file(s): {}", stats.messages, stats.payload_bytes,
                 stats.files.size(), fmt::join(stats.files, " "));
    return 0;
  });
}
