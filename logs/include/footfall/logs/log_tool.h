#pragma once
/// @file log_tool.h
/// @brief footfall-log's pieces (docs/logs.md): `info` (what a log holds), `cat` (messages as JSON
///        lines), `export` (a plan of the log as plan.json, CSV or its SVG picture) and `export --scene`
///        (an MCAP file with a foxglove.SceneUpdate channel that Foxglove's 3-D panel plays).

#include <ostream>
#include <string>

#include "footfall/cito/plan/plan.h"
#include "footfall/logs/mcap.h"
#include "footfall/logs/recorder.h"  // TopicFilter

namespace footfall::logs {

/// Text of `footfall-log info`: file size, chunks and compression, whether the file was closed (or
/// where it was cut), time range, and per channel its topic, schema, encoding, message count, bytes
/// and QoS metadata.
std::string InfoText(const McapReader& log);

/// @brief Which messages `cat` prints.
struct CatOptions {
  TopicFilter filter;
  double start_s = 0.0;        ///< from the log's first message
  double duration_s = -1.0;    ///< < 0: to the end
  std::string request_id;      ///< only messages whose request_id (or job_id's request) is this; empty: all
  size_t max_string = 0;       ///< cut strings longer than this (plan_json ...) with "...(N bytes)"; 0: never
};

/// Writes one JSON object per message: {"topic", "log_time", "publish_time", "sequence", "message"}.
/// Returns the number written.
/// @throws IdlError naming the message that does not decode.
size_t Cat(const McapReader& log, const CatOptions& options, std::ostream& out);

/// @brief A plan found in a log, and the problem it solved.
struct LoggedPlan {
  cito::Plan plan;
  std::string problem_yaml;  ///< of its request (PlanRequest or Job sample); empty if not in the log
  std::string source;        ///< "best_plan revision 3 of request r-1" or "job_result of job r-1/0"
};

/// The request's last best plan (highest revision), or with `job_id` the result of that job.
/// @throws std::runtime_error naming the file and the id if there is none.
LoggedPlan FindPlan(const McapReader& log, const std::string& request_id, const std::string& job_id);

/// The plan as CSV: one row per knot, t, q (by coordinate name), v, u (by input name), lambda_n and phi
/// per contact; names from the problem's model when known, else q0, q1, ...
std::string PlanCsv(const LoggedPlan& plan);

/// Writes `plan` as `path`: ".json" the core's plan file, ".csv" PlanCsv, ".svg" the core's motion
/// picture (cito/pictures/svg.h; needs the problem).
/// @throws std::runtime_error naming the file or the missing problem.
void ExportPlan(const LoggedPlan& plan, const std::string& path);

/// Writes an MCAP file with one channel "/footfall/scene" (schema "foxglove.SceneUpdate", encoding
/// "jsonschema"; messages "json"), one SceneUpdate per knot at its time from `start_ns`: the robot's
/// stick figure (the model's Draw) as lines, each contact point in contact as a sphere with an arrow
/// of its impulse, the terrain boxes and ground as cubes. Planar x-z becomes the 3-D x-z plane (y = 0).
/// @throws std::runtime_error if the problem is not known or the file cannot be written.
void ExportScene(const LoggedPlan& plan, const std::string& path, uint64_t start_ns);

}  // namespace footfall::logs
