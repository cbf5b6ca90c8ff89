// footfall-follow: an example online consumer. Subscribes to best plans and
// streams the reference an MPC tracker would consume — interpolated state
// (q, v linear between knots) and feed-forward input (u and average contact
// force lambda/dt, held over each step) — at a fixed rate, to stdout or CSV.
// A consumer that joins late still gets the last best plan (TRANSIENT_LOCAL).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <thread>

#include "footfall/cito/plan/plan.h"
#include "footfall/services/options.h"
#include "footfall/services/signals.h"
#include "footfall/services/topics.h"

using namespace footfall;
using namespace std::chrono_literals;

namespace {

/// Writes one CSV row per sample of the reference at `rate` Hz over the plan's horizon.
void Stream(const cito::Plan& plan, double rate, bool pace, std::FILE* out, const std::string& request_id,
            uint32_t revision) {
  const auto& tr = plan.trajectory;
  if (tr.size() < 2) return;
  const int nq = static_cast<int>(tr[0].q.size()), nu = static_cast<int>(tr[0].u.size());
  const int nc = static_cast<int>(tr[0].lambda_n.size());
  std::fprintf(out, "# request %s revision %u cost %.9g\nt", request_id.c_str(), revision, plan.cost);
  for (int i = 0; i < nq; ++i) std::fprintf(out, ",q%d", i);
  for (int i = 0; i < nq; ++i) std::fprintf(out, ",v%d", i);
  for (int i = 0; i < nu; ++i) std::fprintf(out, ",u%d", i);
  for (int c = 0; c < nc; ++c) std::fprintf(out, ",fn%d,ft%d", c, c);
  std::fprintf(out, "\n");
  const double T = tr.back().t, dt = plan.dt > 0 ? plan.dt : tr[1].t - tr[0].t;
  const auto start = std::chrono::steady_clock::now();
  const long samples = static_cast<long>(std::floor(T * rate + 1e-9)) + 1;
  for (long s = 0; s < samples && !services::ShutdownRequested(); ++s) {
    const double t = s / rate;
    size_t k = std::min(tr.size() - 2, static_cast<size_t>(std::max(0.0, std::floor(t / dt))));
    const double a = std::clamp((t - tr[k].t) / dt, 0.0, 1.0);
    std::fprintf(out, "%.6f", t);
    for (int i = 0; i < nq; ++i) std::fprintf(out, ",%.9g", (1 - a) * tr[k].q[i] + a * tr[k + 1].q[i]);
    for (int i = 0; i < nq; ++i) std::fprintf(out, ",%.9g", (1 - a) * tr[k].v[i] + a * tr[k + 1].v[i]);
    for (int i = 0; i < nu; ++i) std::fprintf(out, ",%.9g", tr[k].u[i]);
    for (int c = 0; c < nc; ++c) std::fprintf(out, ",%.9g,%.9g", tr[k].lambda_n[c] / dt, tr[k].lambda_t[c] / dt);
    std::fprintf(out, "\n");
    if (pace) std::this_thread::sleep_until(start + std::chrono::duration<double>((s + 1) / rate));
  }
  std::fflush(out);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"footfall-follow: streams the best plan's reference at a fixed rate"};
  services::CommonOptions common;
  common.log_level = "warn";
  services::AddCommonOptions(app, common);
  double rate = 500.0, wait_s = 0.0;
  std::string csv_path, request_filter;
  bool no_pace = false, once = false;
  app.add_option("--rate", rate, "samples per second")->check(CLI::Range(1.0, 100000.0));
  app.add_option("--csv", csv_path, "write to this file instead of stdout");
  app.add_option("--request", request_filter, "follow only this request id");
  app.add_flag("--no-pace", no_pace, "write as fast as possible instead of in real time");
  app.add_flag("--once", once, "exit after streaming one final plan");
  app.add_option("--wait", wait_s, "with --once: give up after this many seconds (0: forever)");
  CLI11_PARSE(app, argc, argv);
  if (!services::StartProcess("footfall-follow", common)) return 2;
  std::FILE* out = stdout;
  if (!csv_path.empty() && !(out = std::fopen(csv_path.c_str(), "w"))) {
    std::fprintf(stderr, "footfall-follow: error: cannot write '%s'\n", csv_path.c_str());
    return 2;
  }
  try {
    services::Participant participant(common.ToParticipantOptions("footfall-follow", services::Role::kClient));
    std::mutex m;
    std::condition_variable cv;
    std::optional<msg::BestPlan> latest;
    auto reader = services::MakeReader<msg::BestPlan>(
        participant, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
          if (!request_filter.empty() && b.request_id() != request_filter) return;
          std::lock_guard<std::mutex> lock(m);
          latest = b;
          cv.notify_all();
        }});
    const auto t0 = std::chrono::steady_clock::now();
    while (!services::ShutdownRequested()) {
      std::optional<msg::BestPlan> b;
      {
        std::unique_lock<std::mutex> lock(m);
        cv.wait_for(lock, 100ms, [&] { return latest.has_value(); });
        b.swap(latest);
      }
      if (!b) {
        if (once && wait_s > 0 && std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(wait_s)) {
          std::fprintf(stderr, "footfall-follow: no best plan within %.1f s\n", wait_s);
          return 1;
        }
        continue;
      }
      try {
        const cito::Plan plan = cito::PlanFromJson(b->plan_json());
        Stream(plan, rate, !no_pace, out, b->request_id(), b->revision());
      } catch (const std::exception& e) {
        spdlog::error("best plan of {} unusable: {}", b->request_id(), e.what());
        continue;
      }
      if (once && b->final_plan()) break;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "footfall-follow: error: %s\n", e.what());
    return 1;
  }
  if (out != stdout) std::fclose(out);
  return 0;
}
