// footfall-warmstart: the warm-start generator process. Wiring only: options -> participant ->
// WarmStartService (warmstart_service.h).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "footfall/services/ids.h"
#include "footfall/services/options.h"
#include "warmstart_service.h"

using namespace footfall;

int main(int argc, char** argv) {
  CLI::App app{"footfall-warmstart: answers warm-start queries from a nearest-neighbour trajectory library"};
  services::CommonOptions common;
  services::AddCommonOptions(app, common);
  warmstart::WarmStartServiceConfig config;
  config.service_id = "warmstart-" + std::to_string(getpid());
  int budget_ms = static_cast<int>(config.generator.budget.count());
  bool read_only = false;
  app.add_option("--library", config.library_path, "library file (loaded at start, saved as it grows); "
                 "missing or corrupt: an empty library");
  app.add_option("-k,--neighbours", config.generator.k, "neighbours per query")->check(CLI::Range(1, 16));
  app.add_flag("!--no-blend", config.generator.blend, "do not offer the blend of the neighbours");
  app.add_option("--budget-ms", budget_ms, "time per query for retrieval and adaptation")->check(CLI::Range(1, 60000));
  app.add_option("--max-entries", config.library.max_entries, "library size bound (LRU eviction)")
      ->check(CLI::Range(size_t{1}, size_t{1000000}));
  app.add_option("--merge-distance", config.library.merge_distance, "near-duplicate radius (scaled feature units)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_flag("--read-only", read_only, "never add plans to the library");
  app.add_option("--id", config.service_id, "service id in replies");
  std::string requires_referee = "on";
  app.add_option("--library-requires-referee", requires_referee,
                 "add a best plan only if it passes the MuJoCo referee, re-run here (docs/referee.md)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  app.add_option("--referee-controller", config.referee.controller,
                 "feedback while tracking: pd | lqr | pd+lqr | auto (footfall-verify's and the gateway's default; "
                 "docs/referee.md). pd is faster (1-3 s less per failing hopper plan)")
      ->transform(CLI::CheckedTransformer(referee::TrackingControllerNames(), CLI::ignore_case))
      ->capture_default_str();
  app.add_option("--referee-max-defect", config.referee.max_position_defect, "m, bound on the one-step position defect")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--referee-max-base-error", config.referee.max_base_error, "m, bound on the tracking base error")
      ->check(CLI::PositiveNumber)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (auto bad = services::CheckIds({{"--id", config.service_id}})) {
    std::fprintf(stderr, "footfall-warmstart: error: %s %s\n", bad->field.c_str(), bad->message.c_str());
    return 2;
  }
  config.requires_referee = requires_referee == "on";
  config.generator.budget = std::chrono::milliseconds(budget_ms);
  config.grow = !read_only;
  if (!services::StartProcess("footfall-warmstart", common)) return 2;
  try {
    services::Participant participant(common.ToParticipantOptions("footfall-warmstart " + config.service_id, services::Role::kWarmStart));
    warmstart::WarmStartService service(participant, config);
    service.Run();
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 1;
  }
  return 0;
}
