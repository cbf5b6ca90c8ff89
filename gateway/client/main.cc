// footfall: the command-line client of the pipeline.
//   footfall plan --problem FILE.yaml [--deadline 2s] --out plan.json
// submits the problem to the gateway over DDS, shows progress (variants
// finished, best cost so far) and writes the best plan (the same JSON as
// footfall-solve). Exit codes: 0 valid plan, 1 failed or timed out (reason on
// stderr), 2 bad input.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <map>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/cito/pictures/quadruped_svg.h"
#include "footfall/cito/pictures/svg.h"
#include "footfall/cito/text.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/services/conversions.h"
#include "footfall/services/gateway_presence.h"
#include "footfall/services/ids.h"
#include "footfall/services/logging.h"
#include "footfall/services/options.h"
#include "footfall/services/signals.h"
#include "footfall/services/topics.h"

using namespace footfall;
using namespace std::chrono_literals;
using dds_sample_info = eprosima::fastdds::dds::SampleInfo;

namespace {

double ParseDuration(const std::string& text) {
  // "2s", "500ms", "1.5" (seconds)
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {  // std::stod's own message is only "stod"
    throw std::invalid_argument("'" + cito::Excerpt(text) + "' is not a duration (e.g. 2s, 500ms, 1.5)");
  }
  const std::string unit = text.substr(used);
  if (unit == "ms") v /= 1000.0;
  else if (unit == "min") v *= 60.0;
  else if (!(unit.empty() || unit == "s"))
    throw std::invalid_argument("unknown unit '" + cito::Excerpt(unit) + "' (expected s, ms or min)");
  if (!(v >= 0.0) || v > 86400) throw std::invalid_argument("'" + cito::Excerpt(text) + "' is not within 0 s .. 1 day");
  return v;
}

std::string VerdictWord(msg::RefereeVerdict v) {
  switch (v) {
    case msg::REFEREE_PASS: return "pass";
    case msg::REFEREE_FAIL: return "fail";
    case msg::REFEREE_NOT_RUN: return "not_run";
  }
  return "not_run";
}

/// The plan file: the core's plan JSON with the gateway's referee verdict as a top-level
/// "referee" object after "valid" (docs/topics.md). The core's reader ignores the extra key, so
/// the file stays a plan for footfall-verify, --warm-start and the core.
std::string PlanFileText(const cito::Plan& plan, const msg::RefereeNumbers& referee) {
  const nlohmann::ordered_json core = nlohmann::ordered_json::parse(cito::PlanToJson(plan));
  nlohmann::ordered_json verdict = nlohmann::ordered_json::object();
  verdict["verdict"] = VerdictWord(referee.verdict());
  verdict["max_defect_m"] = referee.max_defect_m();
  verdict["max_base_error_m"] = referee.max_base_error_m();
  verdict["task_success"] = referee.task_success();
  verdict["reason"] = referee.reason().to_string();
  verdict["time_s"] = referee.time_s();
  // The gateway prefers a pass whatever the cost, so a best plan that failed means none passed.
  if (referee.verdict() == msg::REFEREE_FAIL)
    verdict["note"] = "no plan of this request passed the referee: this is the best failing one";
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& [key, value] : core.items()) {
    out[key] = value;
    if (key == "valid") out["referee"] = verdict;
  }
  if (!out.contains("referee")) out["referee"] = verdict;
  return out.dump(1) + "\n";
}

void WriteTextFile(const std::string& text, const std::string& path) {
  const std::string tmp = path + ".tmp";  // atomic, as cito::WritePlanFile
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write plan file '" + path + "'");
  }
  std::filesystem::rename(tmp, path);
}

/// Asks the gateway to stop `request_id` and waits (`wait_for_done`) for its RequestDone.
bool CancelRequest(services::Writer<msg::CancelRequest>& writer, const std::string& request_id,
                   const std::string& client_id, const std::function<bool()>& wait_for_done) {
  if (!writer.WaitForMatch(1s)) return false;
  msg::CancelRequest c;
  c.request_id(request_id);
  c.schema_version(msg::CURRENT_SCHEMA_VERSION);
  c.client_id(client_id);
  c.sent_unix_ns(services::UnixNanoseconds());
  return writer.Write(c) && wait_for_done();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"footfall: client of the Footfall planning pipeline"};
  services::CommonOptions common;
  common.log_level = "warn";
  common.heap_reserve_mib = 0;  // one request, then exit: a reserve would only delay the start
  auto* plan_cmd = app.add_subcommand("plan", "solve a problem file through the gateway");
  services::AddCommonOptions(*plan_cmd, common);
  std::string problem_path, out_path, deadline_text = "0", warm_path, svg_path;
  std::vector<std::string> strategies;
  unsigned seeds = 1;
  double timeout_s = 120.0, connect_s = 10.0;
  bool quiet = false;
  plan_cmd->add_option("--problem", problem_path, "problem file (YAML)")->required();
  plan_cmd->add_option("--out", out_path, "where to write the best plan (JSON)")->required();
  plan_cmd->add_option("--deadline", deadline_text, "best plan wanted by then, e.g. 2s (0: when all variants end)");
  plan_cmd->add_option("--strategies", strategies, "portfolio strategies (default: the gateway's)");
  plan_cmd->add_option("--seeds", seeds, "cold starts per strategy");
  plan_cmd->add_option("--warm-start", warm_path, "initial guess: a plan file of the same model and horizon");
  plan_cmd->add_option("--timeout", timeout_s, "give up after this many seconds");
  plan_cmd->add_option("--connect-timeout", connect_s, "seconds to wait for a gateway");
  plan_cmd->add_option("--svg", svg_path, "also draw the best plan's motion and contact schedule");
  plan_cmd->add_flag("--quiet", quiet, "no progress output");
  app.require_subcommand(1);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!services::StartProcess("footfall", common)) return 2;

  double deadline_s = 0;
  std::string problem_yaml, warm_json;
  cito::ProblemDefinition problem;
  try {
    deadline_s = ParseDuration(deadline_text);
  } catch (const std::exception& e) {
    std::cerr << "footfall: error: --deadline: " << e.what() << "\n";
    return 2;
  }
  {
    std::ifstream in(problem_path);
    if (!in) {
      std::cerr << "footfall: error: " << problem_path << ": cannot open problem file\n";
      return 2;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    problem_yaml = ss.str();
  }
  try {
    problem = cito::ParseProblem(problem_yaml, problem_path);  // fail fast, before any DDS traffic
  } catch (const std::exception& e) {
    std::cerr << "footfall: error: " << problem_path << ": " << e.what() << "\n";
    return 2;
  }
  if (!warm_path.empty()) {
    try {
      const cito::Plan warm = cito::ReadPlanFile(warm_path);
      cito::CheckWarmStart(warm, problem, "--warm-start");  // the same model and horizon, or bad input
      warm_json = cito::PlanToJson(warm, -1);
    } catch (const cito::ProblemError& e) {
      std::cerr << "footfall: error: " << e.what() << " (" << warm_path << ")\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "footfall: error: --warm-start: " << e.what() << "\n";
      return 2;
    }
  }

  try {
    services::Participant participant(common.ToParticipantOptions("footfall client", services::Role::kClient));
    std::mutex m;
    std::condition_variable cv;
    std::optional<msg::BestPlan> best;
    std::optional<msg::RequestDone> done;
    std::optional<msg::ErrorReport> error;
    int finished = 0;
    char host[256] = {0};
    gethostname(host, sizeof(host) - 1);
    // Both within footfall.idl's Id bound whatever the host name's length (services::DerivedId).
    const std::string client_id = services::DerivedId(host, "-" + std::to_string(getpid()));
    const std::string request_id =
        services::DerivedId(client_id, "-" + std::to_string(services::UnixNanoseconds() % 1000000000ULL));
    // Answers count only from the gateway this request went to: the participant of the first answer
    // (BestPlan, RequestDone or ErrorReport) whose participant also reads our requests; every later
    // answer must come from that participant (issue 13: anyone can write a BestPlan). Its successor
    // counts once that gateway is dead (its GatewayStatus unheard for the lease, or stopped) and the
    // successor announces itself ACTIVE and reads our requests (docs/topics.md "One gateway
    // answers"); answers of an active gateway that came before are held until then.
    std::unique_ptr<services::Writer<msg::PlanRequest>> request_writer;
    using Prefix = services::ParticipantPrefix;
    std::optional<Prefix> gateway;  // under m
    std::optional<Prefix> best_from;  // under m: who wrote `best`
    int refused = 0;                                                 // under m
    int successors = 0;                                              // under m: takeovers followed
    struct Held {
      std::optional<msg::BestPlan> best;
      std::optional<msg::RequestDone> done;
      std::optional<msg::ErrorReport> error;
    };
    std::map<Prefix, Held> held;  // under m: answers of active gateways other than ours, newest kept
    std::unique_ptr<services::GatewayPresence> presence;
    std::chrono::steady_clock::time_point gateway_since;  // under m: when `gateway` was set
    auto successor_allowed = [&](const Prefix& writer) {  // with m held
      if (!gateway || !presence || !request_writer || !request_writer->MatchedParticipant(writer)) return false;
      const auto ours = presence->Peer(*gateway), candidate = presence->Peer(writer);
      // Our gateway is dead when its status lapsed, or when none ever came for twice the lease since
      // its first answer: a live gateway announces itself every 100 ms, and one killed right after
      // its first answer may die before its status writer is discovered here (it never came, in 1
      // of about 5 restarts in Failover.RequestWithANonFinalBestPlanIsFinishedAfterAKill).
      const bool ours_dead = ours ? !ours->alive
                                  : std::chrono::steady_clock::now() - gateway_since > 2 * services::kGatewayStatusLease;
      return ours_dead && candidate && candidate->alive && candidate->role == msg::GATEWAY_ACTIVE;
    };
    auto accept_best = [&](const msg::BestPlan& b, const Prefix& writer) {  // with m held
      // A successor numbers its revisions on from what it knew: take its first one whatever it is.
      if (!best || !best_from || !(*best_from == writer) || b.revision() >= best->revision()) {
        best = b;
        best_from = writer;
      }
    };
    // Switches to a successor and replays what it had already sent. With m held.
    auto switch_to = [&](const Prefix& writer) {
      gateway = writer;
      gateway_since = std::chrono::steady_clock::now();
      ++successors;
      if (auto h = held.find(writer); h != held.end()) {
        if (h->second.best) accept_best(*h->second.best, writer);
        if (h->second.done) done = h->second.done;
        if (h->second.error) error = h->second.error;
      }
      held.clear();
      cv.notify_all();
    };
    auto from_our_gateway = [&](const dds_sample_info& info) {      // with m held
      const auto writer = info.sample_identity.writer_guid().guidPrefix;
      if (!gateway && request_writer && request_writer->MatchedParticipant(writer)) {
        gateway = writer;
        gateway_since = std::chrono::steady_clock::now();
      }
      if (gateway && *gateway == writer) return true;
      if (successor_allowed(writer)) {
        switch_to(writer);
        return true;
      }
      ++refused;
      return false;
    };
    // With m held: a refused answer's slot. Held whether or not its writer is matched to our requests
    // yet: a restarted gateway that resumed the request from its state directory can answer before
    // discovery reports its reader here, and a dropped final answer never comes again. The wait
    // below re-checks the held writers (successor_allowed) until one qualifies; at most kMaxHeld
    // writers, so a flood of forgers costs bounded memory.
    constexpr size_t kMaxHeld = 16;
    auto hold = [&](const dds_sample_info& info) -> Held* {
      const auto writer = info.sample_identity.writer_guid().guidPrefix;
      if (!held.count(writer) && held.size() >= kMaxHeld) {
        // Full: make room by dropping a writer that does not read our requests (no gateway of ours).
        auto stranger = std::find_if(held.begin(), held.end(), [&](const auto& e) {
          return !request_writer || !request_writer->MatchedParticipant(e.first);
        });
        if (stranger == held.end()) return nullptr;
        held.erase(stranger);
      }
      return &held[writer];
    };
    auto best_reader = services::MakeReader<msg::BestPlan>(
        participant, {.on_sample = [&](const msg::BestPlan& b, const dds_sample_info& info) {
          if (b.request_id() != request_id) return;
          std::lock_guard<std::mutex> lock(m);
          if (!from_our_gateway(info)) {
            if (Held* h = hold(info)) h->best = b;
            return;
          }
          accept_best(b, info.sample_identity.writer_guid().guidPrefix);
          cv.notify_all();
        }});
    // Keeps this request's latest sample in `slot` (or, from another gateway, in its held slot) and
    // wakes the wait below.
    auto keep_in = [&m, &cv, &request_id, &from_our_gateway, &hold](auto& slot, auto held_slot) {
      return [&m, &cv, &request_id, &from_our_gateway, &hold, slot = &slot, held_slot](const auto& sample,
                                                                                   const dds_sample_info& info) {
        if (sample.request_id() != request_id) return;
        std::lock_guard<std::mutex> lock(m);
        if (!from_our_gateway(info)) {
          if (Held* h = hold(info)) h->*held_slot = sample;
          return;
        }
        *slot = sample;
        cv.notify_all();
      };
    };
    auto done_reader = services::MakeReader<msg::RequestDone>(participant, {.on_sample = keep_in(done, &Held::done)});
    auto error_reader = services::MakeReader<msg::ErrorReport>(participant, {.on_sample = keep_in(error, &Held::error)});
    // Our gateway's death, or its successor's announcement, may come after the successor's answers.
    presence = std::make_unique<services::GatewayPresence>(participant, false, [&] {
      std::lock_guard<std::mutex> lock(m);
      if (!gateway) return;
      for (const auto& [writer, h] : held)
        if (successor_allowed(writer)) return switch_to(writer);
      cv.notify_all();  // the loop below resends at once to a successor that has not answered yet
    });
    auto result_reader = services::MakeReader<msg::JobResult>(
        participant, {.on_sample = [&](const msg::JobResult& r, const auto&) {
          if (r.request_id() != request_id) return;
          std::lock_guard<std::mutex> lock(m);
          ++finished;
          cv.notify_all();
        }});
    {
      auto writer = services::MakeWriter<msg::PlanRequest>(participant);
      std::lock_guard<std::mutex> lock(m);
      request_writer = std::move(writer);
    }
    auto cancel_writer = services::MakeWriter<msg::CancelRequest>(participant);  // on SIGINT / SIGTERM
    if (!request_writer->WaitForMatch(std::chrono::milliseconds(static_cast<int>(connect_s * 1000)))) {
      std::cerr << "footfall: error: no gateway answered on domain " << common.domain << " within " << connect_s
                << " s (is footfall-gateway running? With DDS Security on a loaded host the handshake can take "
                   "longer: --connect-timeout)\n";
      return 1;
    }
    // Let the result/best-plan readers match the gateway's writers before asking.
    (void)best_reader->WaitForMatch(2s);
    {
      // And every live gateway's request reader, so that a standby follows this request from its
      // first sample (else it learns it from a resend).
      int gateways = 0;
      for (const auto& [prefix, peer] : presence->Peers()) gateways += peer.alive ? 1 : 0;
      if (gateways > 1) (void)request_writer->WaitForMatch(1s, gateways);
    }

    msg::PlanRequest req;
    req.request_id(request_id);
    req.schema_version(msg::CURRENT_SCHEMA_VERSION);
    req.client_id(client_id);
    req.problem_name(problem_path);
    req.problem_yaml(problem_yaml);
    req.deadline_s(deadline_s);
    req.strategies(strategies);
    req.seeds_per_variant(seeds);
    req.warm_start_json(warm_json);
    req.submitted_unix_ns(services::UnixNanoseconds());
    if (!request_writer->Write(req)) {
      std::cerr << "footfall: error: could not send the request\n";
      return 1;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const bool show = !quiet && isatty(STDERR_FILENO);
    std::unique_lock<std::mutex> lock(m);
    int shown_finished = -1;
    uint32_t shown_revision = 0;
    auto last_sent = std::chrono::steady_clock::now();
    int resent_for = 0;  // the takeovers the request was resent for
    while (!done && !error && !services::ShutdownRequested()) {
      // The first sample after discovery can be lost (Fast DDS first-sample gap, docs/topics.md),
      // and a gateway may die before it finished the request: resend until it is done (a gateway
      // ignores a request id it already has), at once when our gateway has a successor.
      bool gateway_dead = false;
      if (gateway) {
        const auto peer = presence->Peer(*gateway);
        gateway_dead = peer && !peer->alive;
      }
      const auto since = std::chrono::steady_clock::now() - last_sent;
      if (since > 2s || (successors != resent_for) || (gateway_dead && since > 500ms)) {
        resent_for = successors;
        last_sent = std::chrono::steady_clock::now();
        (void)request_writer->Write(req);
      }
      const bool timed_out = cv.wait_for(lock, 200ms) == std::cv_status::timeout;
      if (!done && !error)
        for (const auto& [writer, h] : held) {
          if (successor_allowed(writer)) {  // e.g. its reader of our requests is matched only now
            switch_to(writer);
            break;
          }
        }
      if (timed_out && !done && !error &&
          std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(timeout_s)) {
        std::cerr << "footfall: error: no answer within " << timeout_s << " s (request " << request_id << ")\n";
        return 1;
      }
      if (!quiet && (finished != shown_finished || (best && best->revision() != shown_revision))) {
        shown_finished = finished;
        shown_revision = best ? best->revision() : 0;
        std::fprintf(stderr, "%s%d variant(s) finished, best cost %s%s", show ? "\r" : "", finished,
                     best ? std::to_string(best->cost()).c_str() : "-", show ? "   " : "\n");
      }
    }
    if (show) std::fprintf(stderr, "\n");
    if (!done && !error) {  // interrupted: stop the request's jobs rather than leave them running
      lock.unlock();
      const bool cancelled = CancelRequest(*cancel_writer, request_id, client_id, [&] {
        std::unique_lock<std::mutex> relock(m);
        return cv.wait_for(relock, 3s, [&] { return done.has_value(); });
      });
      std::fprintf(stderr, "footfall: interrupted: request %s %s\n", request_id.c_str(),
                   cancelled ? "cancelled" : "not confirmed cancelled (no RequestDone within 3 s)");
      return 1;
    }
    if (successors > 0)
      std::fprintf(stderr, "footfall: note: the gateway changed %d time(s) during this request (a successor took over)\n",
                   successors);
    if (refused > 0)
      std::fprintf(stderr, "footfall: note: %d answer(s) for this request from another participant than its gateway ignored\n",
                   refused);
    if (error) {
      std::cerr << "footfall: error: " << error->field() << ": " << error->message() << "\n";
      return 1;
    }
    if (!done) return 1;
    // The final best plan is written before RequestDone; wait briefly for it.
    cv.wait_for(lock, 1s, [&] { return best && best->final_plan(); });
    if (!best) {
      std::cerr << "footfall: error: no valid plan (" << done->detail() << ")\n";
      return 1;
    }
    cito::Plan plan = cito::PlanFromJson(best->plan_json());
    // Trust no number of the answer: physics and the task re-checked against our own problem.
    plan.check = cito::CheckPlanOf(problem, plan);
    if (const cito::TaskCheck task = cito::CheckTaskOf(problem, plan); !task.ok()) {
      std::cerr << "footfall: error: the best plan does not meet the request: " << cito::Excerpt(task.failures.front(), 300)
                << "\n";
      return 1;
    }
    WriteTextFile(PlanFileText(plan, best->referee()), out_path);
    cito::SvgOptions svg;
    svg.mu = problem.spec.mu;  // the friction panel's cone limit
    if (!svg_path.empty() && problem.quadruped)
      cito::WriteQuadrupedMotionSvg(plan, *problem.quadruped, svg, svg_path);
    else if (!svg_path.empty())
      cito::WriteMotionSvg(plan, *problem.model, problem.spec.terrain, svg, svg_path);
    const msg::RefereeNumbers& referee = best->referee();
    std::string verdict = "referee " + VerdictWord(referee.verdict());
    if (referee.verdict() != msg::REFEREE_NOT_RUN)
      verdict += " (defect " + fmt::format("{:.3g}", referee.max_defect_m()) + " m, base error " +
                 fmt::format("{:.3g}", referee.max_base_error_m()) + " m)";
    if (!referee.reason().to_string().empty()) verdict += ": " + referee.reason().to_string();
    std::fprintf(stderr, "%s: %s, cost %.9g, variant %u (%s/%s on %s), %u of %u variants valid, %.2f s, %s\n",
                 problem_path.c_str(), plan.status.c_str(), plan.cost, best->variant_index(),
                 services::FromStrategy(best->strategy()).c_str(), services::FromBackend(best->backend()).c_str(),
                 best->worker_id().c_str(), done->jobs_succeeded(), done->jobs_total(),
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), verdict.c_str());
    if (referee.verdict() == msg::REFEREE_FAIL)
      std::fprintf(stderr, "footfall: note: no plan passed the referee; this is the best failing one\n");
    return plan.check.valid ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "footfall: error: " << e.what() << "\n";
    return 1;
  }
}
