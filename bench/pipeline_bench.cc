// Pipeline benchmarks over real processes and Fast DDS (shared memory, one host):
//  1. overhead: request -> final best plan, minus the worker's solve time, for a
//     tiny problem, sequential requests: median and p99;
//  2. throughput: the ball example solved N times with 1 planner and with 2.
// Run from the repository root after building:  build/bench/footfall_pipeline_bench [requests]
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

#include "footfall/cito/plan.h"
#include "footfall/services/topics.h"
#include "process.h"

using namespace footfall;
using footfall::testing_support::Process;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

struct Pipeline {
  fs::path dir;
  int domain;
  std::unique_ptr<Process> gateway;
  std::vector<std::unique_ptr<Process>> planners;

  Pipeline(int domain_id, int n_planners) : domain(domain_id) {
    dir = fs::temp_directory_path() / ("footfall_bench_" + std::to_string(domain));
    fs::create_directories(dir);
    gateway = std::make_unique<Process>(
        std::vector<std::string>{FOOTFALL_GATEWAY, "--domain", std::to_string(domain), "--log-level", "warn"},
        dir / "gateway.log");
    for (int i = 0; i < n_planners; ++i)
      planners.push_back(std::make_unique<Process>(
          std::vector<std::string>{FOOTFALL_PLANNER, "--domain", std::to_string(domain), "--id",
                                   "p" + std::to_string(i), "--heartbeat", "0.2", "--log-level", "warn"},
          dir / ("planner" + std::to_string(i) + ".log")));
    std::this_thread::sleep_for(1500ms);  // discovery and first heartbeats
  }
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Sends `n` requests (sequentially if `sequential`, else all at once); returns per-request
/// (latency to the final best plan, worker solve time) and the wall time of the whole batch.
std::pair<std::vector<std::pair<double, double>>, double> Run(int domain, const std::string& yaml, int n,
                                                              bool sequential, const std::string& tag) {
  services::ParticipantOptions po;
  po.domain_id = domain;
  services::Participant participant(po);
  std::mutex m;
  std::condition_variable cv;
  std::map<std::string, std::chrono::steady_clock::time_point> sent, got;
  std::map<std::string, double> solve_time;
  auto best_reader = services::MakeReader<msg::BestPlan>(
      participant, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
        if (!b.final_plan()) return;
        const auto now = std::chrono::steady_clock::now();
        const double st = cito::PlanFromJson(b.plan_json()).solve_time_s;
        std::lock_guard<std::mutex> lock(m);
        if (!got.count(b.request_id())) {
          got[b.request_id()] = now;
          solve_time[b.request_id()] = st;
        }
        cv.notify_all();
      }});
  auto writer = services::MakeWriter<msg::PlanRequest>(participant);
  writer->WaitForMatch(10s);
  best_reader->WaitForMatch(10s);
  std::this_thread::sleep_for(300ms);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    msg::PlanRequest r;
    r.request_id(tag + std::to_string(i));
    r.schema_version(msg::CURRENT_SCHEMA_VERSION);
    r.problem_yaml(yaml);
    r.strategies({"relax"});
    {
      std::lock_guard<std::mutex> lock(m);
      sent[r.request_id()] = std::chrono::steady_clock::now();
    }
    (void)writer->Write(r);
    if (sequential) {
      std::unique_lock<std::mutex> lock(m);
      cv.wait_for(lock, 30s, [&] { return got.count(r.request_id()) > 0; });
    }
  }
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, 600s, [&] { return static_cast<int>(got.size()) == n; });
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<std::pair<double, double>> out;
  std::lock_guard<std::mutex> lock(m);
  for (const auto& [id, t] : got)
    out.emplace_back(std::chrono::duration<double>(t - sent[id]).count(), solve_time[id]);
  return {out, wall};
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  const int n_overhead = argc > 1 ? std::atoi(argv[1]) : 100;
  const int n_throughput = argc > 2 ? std::atoi(argv[2]) : 20;
  // A tiny problem: the thrown ball with 4 steps (whatever its status, the plan is final).
  const std::string tiny =
      "model: bouncing_ball\nhorizon: {steps: 4, dt: 0.1}\nfriction: {mu: 0.5}\n"
      "initial: {q: [0.0, 0.3], v: [0, 0]}\ncosts: {}\n";
  {
    Pipeline p(180, 1);
    auto [samples, wall] = Run(p.domain, tiny, n_overhead, true, "overhead-");
    std::vector<double> overhead;
    for (auto [lat, st] : samples) overhead.push_back((lat - st) * 1e3);
    std::printf("overhead (request -> final best plan, minus solve time), %zu sequential requests: "
                "median %.2f ms, p99 %.2f ms\n",
                overhead.size(), Percentile(overhead, 0.5), Percentile(overhead, 0.99));
  }
  const std::string ball = ReadFile(std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml");
  double walls[2];
  for (int planners : {1, 2}) {
    Pipeline p(181 + planners, planners);
    auto [samples, wall] = Run(p.domain, ball, n_throughput, false, "tp-");
    walls[planners - 1] = wall;
    std::printf("throughput, %d planner(s): %zu ball solves in %.2f s = %.2f solves/s\n", planners,
                samples.size(), wall, samples.size() / wall);
  }
  std::printf("speed-up 2 vs 1 planners: %.2fx\n", walls[0] / walls[1]);
  return 0;
}
