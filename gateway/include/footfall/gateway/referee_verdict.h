#pragma once
/// @file referee_verdict.h
/// @brief The MuJoCo referee's word on one result, as the gateway keeps and publishes it
/// (docs/referee.md, docs/topics.md "best_plan").

#include <string>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/referee/referee.h"

namespace footfall::gateway {

/// @brief What the referee said about a plan: pass, fail, or nothing (not run).
struct RefereeVerdict {
  enum class Kind { kNotRun, kPass, kFail };
  Kind kind = Kind::kNotRun;
  double max_defect_m = 0.0;      ///< max one-step position defect (m); 0 when not run
  double max_base_error_m = 0.0;  ///< max tracking base error (m); 0 when not run
  bool task_success = false;      ///< the goal, footholds and standing at t_N
  /// Why it failed (the referee's reasons, defect and tracking first), or why it was not run;
  /// empty when it passed. At most kMaxReasonBytes.
  std::string reason;
  double time_s = 0.0;            ///< wall time of the referee run
  bool operator==(const RefereeVerdict&) const = default;
};

/// The bound of RefereeVerdict::reason (the IDL's string<256> holds 256 bytes).
inline constexpr size_t kMaxReasonBytes = 255;

/// "pass" | "fail" | "not_run".
const char* ToString(RefereeVerdict::Kind kind);
/// The inverse of ToString; throws std::invalid_argument for another word.
RefereeVerdict::Kind VerdictKindFromString(const std::string& word);
/// Selection rank: pass 2, not run 1, fail 0 (a plan nobody judged may still pass).
int Rank(RefereeVerdict::Kind kind);

/// `text` cut to at most `max_bytes` bytes, ending in "..." when cut, never inside a UTF-8
/// character.
std::string Bounded(const std::string& text, size_t max_bytes = kMaxReasonBytes);

/// Runs the referee on `plan` against `problem` (the request's own problem, never the wire's).
/// `plan_json` is the plan's text, read only for "input_interpolation" (empty: zero-order hold).
/// Input that does not fit the problem, or a model MuJoCo cannot take, gives kNotRun with the
/// error as the reason: the referee did not judge the plan.
RefereeVerdict JudgeWithReferee(const cito::ProblemDefinition& problem, const cito::Plan& plan,
                                const std::string& plan_json, const referee::RefereeOptions& options);

/// The verdict of a finished report (reason bounded, time not set).
RefereeVerdict VerdictOf(const referee::RefereeReport& report);

}  // namespace footfall::gateway
