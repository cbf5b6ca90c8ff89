// Fuzz target: what the gateway does with a PlanRequest sample from any participant
// (GatewayService::Admit, gateway/app), minus the DDS writes: CheckRequest (gateway/app/request_check.h,
// the very function Admit calls: ids, schema version, deadline, seeds, strategy and backend names,
// the request's warm start), the portfolio's job ids, the problem text (ParseProblem, as
// GatewayService::ParseProblemOf); then, for a request that passes, the re-verification of a result
// (CheckPlan, CheckPlanMeetsTask against the request's own problem), fed the warm start as a
// worker's plan.
//
// Input: a first line of tab-separated fields
//   request_id, client_id, schema_version, deadline_s, seeds_per_variant, strategies (a,b), backends
// then the problem YAML, optionally followed by a line "%%warm_start_json" and the plan JSON.
// Contract: each step returns or throws the error the gateway turns into an ErrorReport naming the
// field; no input crashes, and a job id never exceeds the bound.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/gateway/portfolio.h"
#include "request_check.h"
#include "footfall/services/conversions.h"
#include "footfall/services/ids.h"

namespace {

namespace cito = footfall::cito;
namespace msg = footfall::msg;
namespace services = footfall::services;

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  return out;
}

double Number(const std::vector<std::string>& f, size_t i) {
  return i < f.size() ? std::strtod(f[i].c_str(), nullptr) : 0.0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t newline = input.find('\n');
  const std::vector<std::string> head = Split(input.substr(0, newline), '\t');
  std::string problem = newline == std::string::npos ? std::string() : input.substr(newline + 1), warm;
  static const std::string kWarmMark = "%%warm_start_json\n";
  if (const size_t w = problem.find(kWarmMark); w != std::string::npos) {
    warm = problem.substr(w + kWarmMark.size());
    problem.resize(w);
  }
  msg::PlanRequest r;
  r.request_id(head.size() > 0 ? head[0] : "");
  r.client_id(head.size() > 1 ? head[1] : "");
  r.schema_version(static_cast<uint32_t>(Number(head, 2)));
  r.deadline_s(Number(head, 3));
  r.seeds_per_variant(static_cast<uint32_t>(Number(head, 4)));
  if (head.size() > 5) r.strategies(Split(head[5], ','));
  if (head.size() > 6) r.backends(Split(head[6], ','));
  r.problem_yaml(problem);
  r.warm_start_json(warm);

  const auto checked = footfall::gateway::CheckRequest(r, footfall::gateway::PortfolioConfig{});
  if (std::holds_alternative<footfall::gateway::RequestRefusal>(checked)) {
    // Refused under the bounded id, the only key it can have.
    if (services::BoundedId(r.request_id()).size() > services::kMaxIdBytes) std::abort();
    return 0;
  }
  const auto& pc = std::get<footfall::gateway::PortfolioConfig>(checked);
  cito::Plan plan;
  if (!warm.empty()) plan = cito::PlanFromJson(warm);  // CheckRequest read it already: it must not throw
  for (const auto& v : footfall::gateway::ExpandPortfolio(r.request_id(), pc, warm.empty() ? 0 : 1, services::kMaxIdBytes))
    if (v.job_id.size() > services::kMaxIdBytes) std::abort();
  cito::ProblemDefinition def;
  try {
    def = cito::ParseProblem(r.problem_yaml(), "problem_yaml");
  } catch (const cito::ProblemError&) {
    return 0;
  }
  if (warm.empty()) return 0;
  // A result's plan against the request's problem: the gateway catches std::exception here and
  // drops the result ("unusable plan"), so an exception is an answer; a crash is not.
  try {
    (void)cito::CheckPlan(plan, *def.model, def.spec, def.settings.tolerances);
    (void)cito::CheckPlanMeetsTask(plan, *def.model, def.spec);
  } catch (const std::exception&) {
  }
  return 0;
}
