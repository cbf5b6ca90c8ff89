// footfall-replay: republishes an MCAP log of Footfall's topics with its recorded timing, or re-solves
// a recorded request (--resolve) and compares it with the recorded results (docs/logs.md).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>

#include "footfall/logs/replayer.h"
#include "footfall/logs/resolve.h"
#include "footfall/services/options.h"
#include "tool_main.h"

using namespace footfall;

int main(int argc, char** argv) {
  CLI::App app{"footfall-replay: replays an MCAP log of Footfall topics onto a domain, or re-solves a request of it"};
  services::CommonOptions common;
  services::AddCommonOptions(app, common);
  std::string file, resolve_id;
  logs::ReplayOptions options;
  app.add_option("file", file, "the MCAP log")->required();
  app.add_option("--rate", options.rate, "replay speed (2: twice as fast)")->check(CLI::PositiveNumber);
  app.add_flag("--loop", options.loop, "start over at the end, until interrupted");
  app.add_option("--start", options.start_s, "skip this many seconds of the log")->check(CLI::NonNegativeNumber);
  app.add_option("--duration", options.duration_s, "replay this many seconds of it")->check(CLI::NonNegativeNumber);
  app.add_option("--topics", options.filter.topics, "replay only topics matching one of these regular expressions");
  app.add_option("--exclude", options.filter.exclude, "do not replay topics matching one of these regular expressions");
  app.add_option("--delay", options.delay_s, "seconds between creating the writers and the first message (discovery)")
      ->check(CLI::Range(0.0, 60.0));
  app.add_option("--hold", options.hold_s, "keep the writers this many seconds after the end (late joiners)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_option("--resolve", resolve_id, "instead of replaying: rerun this request's recorded jobs and compare");
  CLI11_PARSE(app, argc, argv);
  // A file that does not read is bad input here: exit code 2, as for bad options.
  return logs::RunTool("footfall-replay", 2, [&] {
    options.filter.Check();
    const logs::McapReader log(file);
    if (!log.summary().stopped.empty())
      std::fprintf(stderr, "footfall-replay: note: %s: %s; read up to there\n", file.c_str(), log.summary().stopped.c_str());
    if (!resolve_id.empty()) {
      const logs::ResolveReport report = logs::Resolve(log, resolve_id);
      std::fputs(logs::FormatResolveReport(report).c_str(), stdout);
      return report.AllMatch() ? 0 : 1;
    }
    if (!services::StartProcess("footfall-replay", common)) return 2;
    services::Participant participant(common.ToParticipantOptions("footfall-replay", services::Role::kNone));
    const logs::ReplayStats stats = logs::Replay(participant, log, options);
    std::vector<double> late = stats.lateness_s;
    std::sort(late.begin(), late.end());
    const auto at = [&](double p) { return late.empty() ? 0.0 : late[static_cast<size_t>(p * (late.size() - 1))]; };
    spdlog::info("replayed {} message(s) of {} topic(s), {} pass(es); lateness median {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms",
                 stats.messages, stats.topics.size(), stats.loops, at(0.5) * 1e3, at(0.99) * 1e3,
                 late.empty() ? 0.0 : late.back() * 1e3);
    return 0;
  });
}
