// Gateway capacity with fake-fast workers (issue 16 item 6): how many jobs per second one gateway
// dispatches, re-verifies (CheckPlan, CheckPlanMeetsTask) and, with --verify on, referees in MuJoCo,
// when its workers answer at once. Each fake worker is its own participant (the gateway takes a
// result only from the participant that announced the worker) that heartbeats a WorkerStatus and
// answers every job assigned to it immediately with one genuine plan of the request's problem,
// solved once here. A client submits --requests requests (--variants each), --concurrent at a
// time, and waits for every RequestDone. From the repository root, after building:
//   build/bench/footfall_gateway_capacity_bench [--workers 1,2,4,8] [--requests 60] [--concurrent 8]
//       [--variants 3] [--verify on|off] [--domain 188] [--example ball_throw.yaml]
// The jobs/s it reports, times a real solve's length, is the number of planners one gateway feeds.
#include <CLI/CLI.hpp>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>
#include <vector>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/services/conversions.h"
#include "footfall/services/topics.h"
#include "process.h"

using namespace footfall;
using namespace std::chrono_literals;
using footfall::testing_support::Process;
using footfall::testing_support::ReadText;

namespace {

services::ParticipantOptions On(int domain, const std::string& name) {
  services::ParticipantOptions po;
  po.domain_id = domain;
  po.name = name;
  return po;
}

/// A worker that answers every job assigned to it at once with `plan_json`.
class FakeWorker {
 public:
  FakeWorker(int domain, std::string id, std::string plan_json, double cost)
      : id_(std::move(id)), plan_json_(std::move(plan_json)), cost_(cost),
        participant_(On(domain, "fake worker " + id_)),
        statuses_(services::MakeWriter<msg::WorkerStatus>(participant_)),
        results_(services::MakeWriter<msg::JobResult>(participant_)),
        jobs_(services::MakeReader<msg::Job>(participant_, {.on_sample = [this](const msg::Job& j, const auto&) {
          if (j.worker_id() != id_) return;
          msg::JobResult r;
          r.job_id(j.job_id());
          r.schema_version(msg::CURRENT_SCHEMA_VERSION);
          r.request_id(j.request_id());
          r.variant_index(j.variant_index());
          r.worker_id(id_);
          r.attempt(j.attempt());
          r.strategy(j.strategy());
          r.backend(j.backend());
          r.seed(j.seed());
          r.status(msg::SOLVE_SOLVED);
          r.cost(cost_);
          r.plan_json(plan_json_);
          (void)results_->WriteFinal(r);
          ++answered;
        }})),
        heartbeat_([this] {
          msg::WorkerStatus s;
          s.worker_id(id_);
          s.schema_version(msg::CURRENT_SCHEMA_VERSION);
          s.state(msg::WORKER_IDLE);
          s.capacity(1);
          for (unsigned long long seq = 0; !stop_; ++seq) {
            s.heartbeat_seq(seq);
            (void)statuses_->Write(s);
            std::this_thread::sleep_for(200ms);
          }
        }) {}
  ~FakeWorker() {
    stop_ = true;
    heartbeat_.join();
    msg::WorkerStatus s;
    s.worker_id(id_);
    s.schema_version(msg::CURRENT_SCHEMA_VERSION);
    s.state(msg::WORKER_STOPPED);
    (void)statuses_->Write(s);
  }
  std::atomic<int> answered{0};

 private:
  std::string id_, plan_json_;
  double cost_;
  std::atomic<bool> stop_{false};
  services::Participant participant_;
  std::unique_ptr<services::Writer<msg::WorkerStatus>> statuses_;
  std::unique_ptr<services::Writer<msg::JobResult>> results_;
  std::unique_ptr<services::Reader<msg::Job>> jobs_;
  std::thread heartbeat_;
};

struct Run {
  double wall_s = 0;
  int done = 0, succeeded_jobs = 0;
};

Run Measure(int domain, int workers, int requests, int concurrent, int variants, const std::string& problem_yaml,
            const std::string& plan_json, double cost, const std::string& gateway_log, bool verify) {
  Process gateway({FOOTFALL_GATEWAY, "--domain", std::to_string(domain), "--verify", verify ? "on" : "off"},
                  gateway_log);
  if (!gateway.WaitForLog("gateway ready", 15s)) {
    std::fprintf(stderr, "gateway did not start:\n%s\n", gateway.Log().c_str());
    return {};
  }
  std::vector<std::unique_ptr<FakeWorker>> fakes;
  for (int w = 0; w < workers; ++w)
    fakes.push_back(std::make_unique<FakeWorker>(domain, "fake-" + std::to_string(w), plan_json, cost));
  for (int w = 0; w < workers; ++w)
    if (!gateway.WaitForLog("worker fake-" + std::to_string(w) + " joined", 10s)) {
      std::fprintf(stderr, "fake worker %d not joined\n", w);
      return {};
    }
  std::this_thread::sleep_for(500ms);  // a worker gets jobs from its second heartbeat on
  services::Participant client(On(domain, "capacity bench client"));
  std::mutex m;
  std::condition_variable cv;
  std::map<std::string, msg::RequestDone> done;
  auto done_reader = services::MakeReader<msg::RequestDone>(client, {.on_sample = [&](const msg::RequestDone& d, const auto&) {
    std::lock_guard<std::mutex> lock(m);
    done.emplace(d.request_id(), d);
    cv.notify_all();
  }});
  auto request_writer = services::MakeWriter<msg::PlanRequest>(client);
  if (!request_writer->WaitForMatch(10s)) return {};
  std::this_thread::sleep_for(300ms);  // the first sample after discovery can be lost (docs/topics.md)
  const std::vector<std::string> strategies{"relax", "alm", "fb"};
  const auto t0 = std::chrono::steady_clock::now();
  std::set<std::string> open;
  int next = 0;
  const auto end = t0 + 120s;
  std::unique_lock<std::mutex> lock(m);
  while (static_cast<int>(done.size()) < requests && std::chrono::steady_clock::now() < end) {
    while (next < requests && static_cast<int>(open.size()) < concurrent) {
      msg::PlanRequest r;
      r.request_id("cap-" + std::to_string(workers) + "-" + std::to_string(next++));
      r.schema_version(msg::CURRENT_SCHEMA_VERSION);
      r.client_id("capacity-bench");
      r.problem_yaml(problem_yaml);
      r.strategies({strategies.begin(), strategies.begin() + std::min<size_t>(variants, strategies.size())});
      if (variants > 3) r.seeds_per_variant(static_cast<uint32_t>((variants + 2) / 3));
      open.insert(r.request_id());
      lock.unlock();
      (void)request_writer->Write(r);
      lock.lock();
    }
    cv.wait_for(lock, 50ms);
    for (auto it = open.begin(); it != open.end();) it = done.count(*it) ? open.erase(it) : std::next(it);
  }
  Run run;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.done = static_cast<int>(done.size());
  for (const auto& [id, d] : done) run.succeeded_jobs += static_cast<int>(d.jobs_succeeded());
  lock.unlock();
  fakes.clear();
  gateway.Stop(SIGTERM);
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"footfall_gateway_capacity_bench: one gateway fed by fake workers that answer at once"};
  std::string worker_list = "1,2,4,8", example = "ball_throw.yaml", verify = "on";
  int requests = 60, concurrent = 8, variants = 3, domain = 188;
  app.add_option("--workers", worker_list, "comma-separated fake-worker counts");
  app.add_option("--requests", requests, "requests per run")->check(CLI::Range(1, 100000));
  app.add_option("--concurrent", concurrent, "requests open at once")->check(CLI::Range(1, 1000));
  app.add_option("--variants", variants, "jobs per request (relax, alm, fb, then seeds)")->check(CLI::Range(1, 192));
  app.add_option("--verify", verify, "the gateway's MuJoCo referee")->check(CLI::IsMember({"on", "off"}));
  app.add_option("--domain", domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--example", example, "problem file in examples/ (its plan is every answer)");
  CLI11_PARSE(app, argc, argv);

  const std::string problem_yaml = ReadText(std::string(FOOTFALL_EXAMPLES) + "/" + example);
  const cito::Plan plan = cito::SolveCito(cito::ParseProblem(problem_yaml, example));
  if (!plan.check.valid) {
    std::fprintf(stderr, "%s: the one real solve is not valid (%s)\n", example.c_str(), plan.status.c_str());
    return 1;
  }
  const std::string plan_json = cito::PlanToJson(plan, -1);
  std::printf("gateway capacity: %s (plan %zu bytes), %d requests x %d variants, %d open at once, referee %s\n",
              example.c_str(), plan_json.size(), requests, variants, concurrent, verify.c_str());
  std::printf("%8s %10s %10s %12s %10s\n", "workers", "wall s", "requests", "requests/s", "jobs/s");
  std::stringstream list(worker_list);
  for (std::string item; std::getline(list, item, ',');) {
    const int workers = std::atoi(item.c_str());
    if (workers < 1) continue;
    const std::string log =
        (std::filesystem::temp_directory_path() / ("footfall_gateway_capacity_" + std::to_string(workers) + ".log")).string();
    const Run r = Measure(domain, workers, requests, concurrent, variants, problem_yaml, plan_json, plan.cost, log,
                          verify == "on");
    if (r.wall_s <= 0) return 1;
    std::printf("%8d %10.2f %10d %12.2f %10.1f%s\n", workers, r.wall_s, r.done, r.done / r.wall_s,
                r.succeeded_jobs / r.wall_s, r.done < requests ? "  (timed out)" : "");
    std::fflush(stdout);
  }
  return 0;
}
