#include "footfall/logs/resolve.h"

#include <atomic>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "footfall/logs/log_view.h"
#include "footfall/logs/omgidl.h"
#include "job_runner.h"

namespace footfall::logs {

namespace {

/// Largest |a - b| of one member over all knots; NaN if the shapes differ.
double MaxDifference(const cito::Plan& a, const cito::Plan& b, Eigen::VectorXd cito::Knot::*member) {
  if (a.trajectory.size() != b.trajectory.size()) return std::nan("");
  double d = 0;
  for (size_t k = 0; k < a.trajectory.size(); ++k) {
    const auto& x = a.trajectory[k].*member;
    const auto& y = b.trajectory[k].*member;
    if (x.size() != y.size()) return std::nan("");
    if (x.size() > 0) d = std::max(d, (x - y).cwiseAbs().maxCoeff());
  }
  return d;
}

}  // namespace

bool ResolveReport::AllMatch() const {
  for (const auto& j : jobs)
    if (j.comparable && !j.matches) return false;
  return true;
}

ResolveReport Resolve(const McapReader& log, const std::string& request_id) {
  LogView view(log);
  std::map<std::string, nlohmann::ordered_json> jobs;  // job_id -> last attempt's Job
  view.ForEach("footfall/job", [&](const Message&, const nlohmann::ordered_json& j) {
    if (j.value("request_id", "") != request_id) return;
    auto& slot = jobs[j["job_id"].get<std::string>()];
    if (slot.is_null() || slot["attempt"].get<unsigned>() <= j["attempt"].get<unsigned>()) slot = j;
  });
  if (jobs.empty()) throw std::runtime_error(log.name() + ": no footfall/job sample of request '" + request_id + "'");
  std::map<std::pair<std::string, unsigned>, nlohmann::ordered_json> results;  // (job_id, attempt) -> JobResult
  view.ForEach("footfall/job_result", [&](const Message&, const nlohmann::ordered_json& r) {
    if (r.value("request_id", "") == request_id) results[{r["job_id"].get<std::string>(), r["attempt"].get<unsigned>()}] = r;
  });

  ResolveReport report;
  report.request_id = request_id;
  for (const auto& [job_id, j] : jobs) {
    ResolvedJob out;
    out.job_id = job_id;
    out.strategy = EnumeratorWord(j["strategy"].get<std::string>());
    out.backend = EnumeratorWord(j["backend"].get<std::string>());
    out.seed = j["seed"].get<unsigned>();
    out.attempt = j["attempt"].get<unsigned>();
    // The worker's JobSpec (planners/worker/main.cc) from the same fields.
    const planner::JobSpec spec{job_id, j["problem_yaml"].get<std::string>(), out.strategy, out.backend,
                                j["warm_start_json"].get<std::string>(), out.seed};
    std::atomic<bool> cancel{false};
    out.resolved = planner::RunJob(spec, cancel, nullptr);
    auto r = results.find({job_id, out.attempt});
    if (r != results.end()) {
      const auto& rec = r->second;
      out.has_recorded = true;
      out.recorded_status = EnumeratorWord(rec["status"].get<std::string>());
      out.recorded_cost = rec["cost"].get<double>();
      out.recorded_iterations = rec["iterations"].get<unsigned>();
      out.recorded_message = rec["message"].get<std::string>();
      const std::string plan_json = rec["plan_json"].get<std::string>();
      out.max_q_difference = out.max_v_difference = out.max_u_difference = std::nan("");
      if (!plan_json.empty()) {
        const cito::Plan recorded = cito::PlanFromJson(plan_json);
        out.max_q_difference = MaxDifference(recorded, out.resolved, &cito::Knot::q);
        out.max_v_difference = MaxDifference(recorded, out.resolved, &cito::Knot::v);
        out.max_u_difference = MaxDifference(recorded, out.resolved, &cito::Knot::u);
      }
      const bool clocked = out.recorded_message.find("time limit") != std::string::npos ||
                           out.resolved.message.find("time limit") != std::string::npos;
      out.comparable = out.recorded_status != "cancelled" && !clocked;
      const double worst = std::max({out.max_q_difference, out.max_v_difference, out.max_u_difference});
      out.matches = out.recorded_status == out.resolved.status && out.recorded_cost == out.resolved.cost &&
                    out.recorded_iterations == static_cast<unsigned>(out.resolved.iterations) &&
                    (plan_json.empty() ? out.resolved.trajectory.empty() : worst <= 1e-12);
    } else {
      out.comparable = false;  // nothing recorded to compare with
    }
    report.jobs.push_back(std::move(out));
  }
  return report;
}

std::string FormatResolveReport(const ResolveReport& report) {
  std::ostringstream s;
  int matched = 0, comparable = 0;
  for (const auto& j : report.jobs) {
    s << fmt::format("job {} ({}/{}, seed {}, attempt {}):\n", j.job_id, j.strategy, j.backend, j.seed, j.attempt);
    if (j.has_recorded)
      s << fmt::format("  recorded: status {} cost {:.17g} iterations {}\n", j.recorded_status, j.recorded_cost,
                       j.recorded_iterations);
    else
      s << "  recorded: no result of this attempt in the log\n";
    s << fmt::format("  resolved: status {} cost {:.17g} iterations {} ({:.2f} s)\n", j.resolved.status, j.resolved.cost,
                     j.resolved.iterations, j.resolved.solve_time_s);
    if (j.has_recorded) {
      s << fmt::format("  largest trajectory difference: q {:.3g}, v {:.3g}, u {:.3g}\n", j.max_q_difference,
                       j.max_v_difference, j.max_u_difference);
      if (!j.comparable)
        s << "  not comparable: " << (j.recorded_status == "cancelled" ? "the recorded job was cancelled" : "a wall-clock limit stopped it")
          << "\n";
      else
        s << "  " << (j.matches ? "MATCH" : "MISMATCH") << "\n";
    }
    if (j.comparable) ++comparable, matched += j.matches;
  }
  s << fmt::format("request {}: {} job(s), {} comparable, {} match\n", report.request_id, report.jobs.size(), comparable,
                   matched);
  return s.str();
}

}  // namespace footfall::logs
