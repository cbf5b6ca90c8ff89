// footfall-log: info, cat and export of MCAP logs of Footfall's topics (docs/logs.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "footfall/logs/log_tool.h"
#include "tool_main.h"

using namespace footfall;

int main(int argc, char** argv) {
  CLI::App app{"footfall-log: what an MCAP log of Footfall topics holds, its messages, its plans"};
  app.require_subcommand(1);
  std::string file;
  auto* info = app.add_subcommand("info", "channels, counts, time range, size, compression");
  info->add_option("file", file, "the MCAP log")->required();

  logs::CatOptions cat_options;
  auto* cat = app.add_subcommand("cat", "messages as JSON lines");
  cat->add_option("file", file, "the MCAP log")->required();
  cat->add_option("--topics", cat_options.filter.topics, "only topics matching one of these regular expressions");
  cat->add_option("--exclude", cat_options.filter.exclude, "not topics matching one of these regular expressions");
  cat->add_option("--start", cat_options.start_s, "from this many seconds after the first message")->check(CLI::NonNegativeNumber);
  cat->add_option("--duration", cat_options.duration_s, "this many seconds of messages")->check(CLI::NonNegativeNumber);
  cat->add_option("--request", cat_options.request_id, "only messages of this request_id");
  cat->add_option("--max-string", cat_options.max_string, "cut longer strings (plan_json, problem_yaml)");

  std::string request, job, out, scene;
  auto* exp = app.add_subcommand("export", "a plan of the log as plan.json, CSV or SVG; or a Foxglove scene");
  exp->add_option("file", file, "the MCAP log")->required();
  exp->add_option("--request", request, "the request whose last best plan is exported");
  exp->add_option("--job", job, "or: the job whose result is exported");
  exp->add_option("--out", out, "plan file to write: .json, .csv or .svg");
  exp->add_option("--scene", scene, "MCAP file to write with a foxglove.SceneUpdate channel of the plan");
  CLI11_PARSE(app, argc, argv);
  return logs::RunTool("footfall-log", 1, [&] {
    const logs::McapReader log(file);
    if (!log.summary().stopped.empty())
      std::fprintf(stderr, "footfall-log: note: %s: %s; read up to there\n", file.c_str(), log.summary().stopped.c_str());
    if (info->parsed()) std::fputs(logs::InfoText(log).c_str(), stdout);
    if (cat->parsed()) logs::Cat(log, cat_options, std::cout);
    if (exp->parsed()) {
      if (request.empty() == job.empty()) throw std::invalid_argument("export: give --request or --job");
      if (out.empty() && scene.empty()) throw std::invalid_argument("export: give --out and/or --scene");
      const logs::LoggedPlan plan = logs::FindPlan(log, request, job);
      if (!out.empty()) logs::ExportPlan(plan, out);
      uint64_t first = 0;
      if (!log.messages().empty()) first = log.messages().front().log_time;
      if (!scene.empty()) logs::ExportScene(plan, scene, first);
      std::fprintf(stderr, "footfall-log: exported %s\n", plan.source.c_str());
    }
    return 0;
  });
}
