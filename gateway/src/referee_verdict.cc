#include "footfall/gateway/referee_verdict.h"

#include <chrono>
#include <stdexcept>

#include "footfall/cito/text.h"

namespace footfall::gateway {

const char* ToString(RefereeVerdict::Kind kind) {
  switch (kind) {
    case RefereeVerdict::Kind::kPass: return "pass";
    case RefereeVerdict::Kind::kFail: return "fail";
    case RefereeVerdict::Kind::kNotRun: return "not_run";
  }
  return "not_run";
}

RefereeVerdict::Kind VerdictKindFromString(const std::string& word) {
  if (word == "pass") return RefereeVerdict::Kind::kPass;
  if (word == "fail") return RefereeVerdict::Kind::kFail;
  if (word == "not_run") return RefereeVerdict::Kind::kNotRun;
  throw std::invalid_argument("unknown referee verdict '" + word + "' (expected pass, fail or not_run)");
}

int Rank(RefereeVerdict::Kind kind) {
  switch (kind) {
    case RefereeVerdict::Kind::kPass: return 2;
    case RefereeVerdict::Kind::kNotRun: return 1;
    case RefereeVerdict::Kind::kFail: return 0;
  }
  return 0;
}

std::string Bounded(const std::string& text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  const std::string ellipsis = "...";
  const std::string kept = cito::Utf8Prefix(text, max_bytes > ellipsis.size() ? max_bytes - ellipsis.size() : 0);
  return kept + ellipsis.substr(0, max_bytes - kept.size());
}

RefereeVerdict VerdictOf(const referee::RefereeReport& report) {
  RefereeVerdict v;
  v.kind = report.pass ? RefereeVerdict::Kind::kPass : RefereeVerdict::Kind::kFail;
  v.max_defect_m = report.max_defect_position;
  v.max_base_error_m = report.max_base_error;
  v.task_success = report.task_success;
  // The referee lists the task checks first, then tracking, then the defect; the last two say
  // most in a short line, so they lead.
  std::string reason;
  auto add = [&reason](const std::string& why) { reason += (reason.empty() ? "" : "; ") + why; };
  for (const std::string& why : report.reasons)
    if (why.rfind("task: ", 0) != 0) add(why);
  for (const std::string& why : report.reasons)
    if (why.rfind("task: ", 0) == 0) add(why);
  v.reason = Bounded(reason);
  return v;
}

RefereeVerdict JudgeWithReferee(const cito::ProblemDefinition& problem, const cito::Plan& plan,
                                const std::string& plan_json, const referee::RefereeOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  RefereeVerdict v;
  try {
    v = VerdictOf(referee::JudgePlan(problem, plan, plan_json, options));
  } catch (const std::exception& e) {
    v = RefereeVerdict{};
    v.reason = Bounded(std::string("referee could not run: ") + e.what());
  }
  v.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return v;
}

}  // namespace footfall::gateway
