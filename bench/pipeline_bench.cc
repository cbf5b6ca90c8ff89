// Pipeline benchmarks over real processes and Fast DDS (shared memory, one host):
//  1. overhead: request -> final best plan, minus the worker's solve time, for a
//     tiny problem, sequential requests: median and p99;
//  2. throughput: an example (default the ball) solved N times with 1 planner and with 2.
// Run from the repository root after building:
//   build/bench/footfall_pipeline_bench [requests] [throughput requests] [--breakdown] [--warmup=N]
//       [--throughput-example=hopper_block_towr.yaml] [--heap-reserve=MiB] [--pin]
// The processes run with FOOTFALL_TRACE=1: they keep their trace points (services::TracePoint, wall
// clock) in memory and write them at exit. --breakdown prints the median time of each stage of the
// overhead requests from them. --heap-reserve (default: the services' default, services/tuning.h) is given to
// every process of the run, this one included (its client stands for a long-running consumer);
// 0 measures with glibc's defaults. --pin runs the overhead part with the planner on CPU 1 and the
// gateway and this client on CPU 0 (--cpus; needs CPUs 0 and 1), the solver off the control
// plane's core. (Fast DDS threads of this process that start during the pinned part stay there.)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <sched.h>

#include "footfall/services/conversions.h"
#include "footfall/services/logging.h"
#include "footfall/services/tuning.h"

#include "footfall/cito/plan/plan.h"
#include "footfall/services/topics.h"
#include "process.h"
#ifdef FOOTFALL_DDS_ECHO
#include "dds_test_util.h"
#endif

using namespace footfall;
using footfall::testing_support::Process;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

/// MiB of heap every process of the run reserves (services::ReserveHeap).
int g_heap_reserve_mib = services::kDefaultHeapReserveMiB;

/// `binary` on `domain` with the options every process of the run shares (common options,
/// services/options.h): log level warn, as a deployment that logs only problems
/// (FOOTFALL_LOG_LEVEL overrides it), the run's heap reserve, and `cpus` if not empty.
std::vector<std::string> ProcessArgs(const char* binary, int domain, const std::string& cpus = "") {
  std::vector<std::string> args{binary,          "--domain",       std::to_string(domain),
                                "--log-level",   "warn",           "--heap-reserve",
                                std::to_string(g_heap_reserve_mib)};
  if (!cpus.empty()) args.insert(args.end(), {"--cpus", cpus});
  return args;
}

struct Pipeline {
  fs::path dir;
  int domain;
  std::unique_ptr<Process> gateway;
  std::vector<std::unique_ptr<Process>> planners;

  // pin: the gateway on CPU 0, planner i on CPU i + 1 (see --pin).
  Pipeline(int domain_id, int n_planners, bool pin = false) : domain(domain_id) {
    dir = fs::temp_directory_path() / ("footfall_bench_" + std::to_string(domain));
    fs::create_directories(dir);
    gateway = std::make_unique<Process>(ProcessArgs(FOOTFALL_GATEWAY, domain, pin ? "0" : ""), dir / "gateway.log");
    for (int i = 0; i < n_planners; ++i) {
      std::string id = "p";  // (not "p" + to_string: GCC 12 warns falsely, -Wrestrict)
      id += std::to_string(i);
      std::vector<std::string> args = ProcessArgs(FOOTFALL_PLANNER, domain, pin ? std::to_string(i + 1) : "");
      args.insert(args.end(), {"--id", id, "--heartbeat", "0.2"});
      planners.push_back(std::make_unique<Process>(args, dir / ("planner" + std::to_string(i) + ".log")));
    }
    std::this_thread::sleep_for(1500ms);  // discovery and first heartbeats
  }
};

/// Trace points by (event, id): unix ns. The client's own are "cl_write" and "cl_rx".
using Stamps = std::map<std::pair<std::string, std::string>, long long>;

void ParseTrace(const fs::path& log, Stamps& stamps) {
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("trace ", 0) != 0) continue;  // services::FlushTrace's lines
    std::istringstream f(line.substr(6));
    std::string event, id;
    long long ns;
    if (f >> event >> id >> ns) stamps.emplace(std::make_pair(event, id), ns);
  }
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// Sends `n` requests (sequentially if `sequential`, else all at once); returns per-request
/// (latency to the final best plan, worker solve time) and the wall time of the whole batch.
std::pair<std::vector<std::pair<double, double>>, double> Run(int domain, const std::string& yaml, int n,
                                                              bool sequential, const std::string& tag,
                                                              Stamps* stamps = nullptr) {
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
        const long long now_ns = static_cast<long long>(services::UnixNanoseconds());
        const double st = cito::PlanFromJson(b.plan_json()).solve_time_s;
        std::lock_guard<std::mutex> lock(m);
        // (A late joiner also gets the best plans of earlier runs: count this run's only.)
        if (sent.count(b.request_id()) && !got.count(b.request_id())) {
          got[b.request_id()] = now;
          solve_time[b.request_id()] = st;
          if (stamps) (*stamps)[{"cl_rx", b.request_id()}] = now_ns;
        }
        cv.notify_all();
      },
                     .on_listener_thread = true});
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
      if (stamps) (*stamps)[{"cl_write", r.request_id()}] = static_cast<long long>(services::UnixNanoseconds());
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
  for (const auto& [id, t] : got) {
    out.emplace_back(std::chrono::duration<double>(t - sent[id]).count(), solve_time[id]);
    if (stamps) (*stamps)[{"solve", id}] = static_cast<long long>(solve_time[id] * 1e9);
  }
  return {out, wall};
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

#ifdef FOOTFALL_DDS_ECHO
/// The floor of one hop on this machine now: `n` sequential round trips of a JobResult carrying
/// `plan_bytes` of plan JSON to footfall_dds_echo (echoing on its listener thread, JobResult QoS)
/// and back, `idle` apart; returns the one-way times (round trip / 2) in ms.
std::vector<double> BareHops(int domain, int n, size_t plan_bytes, std::chrono::milliseconds idle) {
  std::vector<std::string> echo_args = ProcessArgs(FOOTFALL_DDS_ECHO, domain);
  echo_args.insert(echo_args.end(), {"--echo", "--inline"});
  Process echo(echo_args, fs::temp_directory_path() / ("footfall_bench_echo_" + std::to_string(domain) + ".log"));
  services::ParticipantOptions po;
  po.domain_id = domain;
  services::Participant participant(po);
  std::mutex m;
  std::condition_variable cv;
  std::string last;
  services::TypedWriter<msg::JobResult, msg::JobResultPubSubType> requests(
      participant, test::kEchoRequestTopic, services::JobResultQos().writer);
  services::TypedReader<msg::JobResult, msg::JobResultPubSubType> replies(
      participant, test::kEchoReplyTopic, services::JobResultQos().reader,
      {.on_sample =
           [&](const msg::JobResult& r, const auto&) {
             std::lock_guard<std::mutex> lock(m);
             last = r.job_id();
             cv.notify_all();
           },
       .on_listener_thread = true});
  requests.WaitForMatch(10s);
  replies.WaitForMatch(10s);
  std::this_thread::sleep_for(500ms);  // the echo's reply writer matches our reader too
  std::vector<double> one_way;
  for (int i = -5; i < n; ++i) {  // 5 unmeasured round trips first
    std::this_thread::sleep_for(idle);
    const std::string id = "hop-" + std::to_string(plan_bytes) + "-" + std::to_string(i);
    const auto t0 = std::chrono::steady_clock::now();
    (void)requests.WriteFinal(test::MakeJobResult(id, std::string(plan_bytes, 'x')));
    std::unique_lock<std::mutex> lock(m);
    if (!cv.wait_for(lock, 5s, [&] { return last == id; })) continue;
    if (i >= 0)
      one_way.push_back(0.5e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return one_way;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  const int n_overhead = argc > 1 ? std::atoi(argv[1]) : 100;
  const int n_throughput = argc > 2 ? std::atoi(argv[2]) : 20;
  bool breakdown = false, pin = false;
  cpu_set_t all_cpus;  // this thread's CPUs before --pin
  CPU_ZERO(&all_cpus);
  int warmup = 0;
  std::string throughput_example = "ball_throw.yaml";
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    // The value of a "--name=value" argument, if `a` is one.
    auto value = [&a](const std::string& name) -> std::optional<std::string> {
      if (a.rfind(name + "=", 0) != 0) return std::nullopt;
      return a.substr(name.size() + 1);
    };
    if (a == "--breakdown") breakdown = true;
    if (a == "--pin") pin = true;
    if (auto v = value("--warmup")) warmup = std::atoi(v->c_str());
    if (auto v = value("--throughput-example")) throughput_example = *v;
    if (auto v = value("--heap-reserve")) g_heap_reserve_mib = std::clamp(std::atoi(v->c_str()), 0, 1024);
  }
  services::ReserveHeap(static_cast<size_t>(g_heap_reserve_mib) << 20);
  setenv(services::kTraceEnv, "1", 1);  // the child processes inherit it
  // A tiny problem: the thrown ball with 4 steps (whatever its status, the plan is final).
  const std::string tiny =
      "model: bouncing_ball\nhorizon: {steps: 4, dt: 0.1}\nfriction: {mu: 0.5}\n"
      "initial: {q: [0.0, 0.3], v: [0, 0]}\ncosts: {}\n";
  {
    Stamps stamps;
    // wk_job_start / wk_solve_end bracket RunJob, the core's whole work on the job.
    Pipeline p(180, 1, pin);
    if (pin) {  // this client with the gateway (until the bare hops)
      (void)sched_getaffinity(0, sizeof(all_cpus), &all_cpus);
      services::PinToCpus({0});
    }
    // --warmup=N: N unmeasured requests first. Each process's shared-memory segment (4 MB) is
    // touched for the first time as samples are written into it, a page fault per fresh page
    // (bare hop of 2.8 kB: 0.175 ms over the first 100 round trips, 0.090 ms over 3000); a
    // long-running deployment has cycled through it (about 800 tiny requests per pass).
    if (warmup > 0) (void)Run(p.domain, tiny, warmup, true, "warmup-");
    auto [samples, wall] = Run(p.domain, tiny, n_overhead, true, "overhead-", &stamps);
    p.gateway->Stop();  // SIGTERM: a clean exit writes the trace points
    for (auto& planner : p.planners) planner->Stop();
    ParseTrace(p.dir / "gateway.log", stamps);
    ParseTrace(p.dir / "planner0.log", stamps);
    std::vector<double> overhead, pipeline;
    for (auto [lat, st] : samples) overhead.push_back((lat - st) * 1e3);
    for (int i = 0; i < n_overhead; ++i) {
      const std::string request = "overhead-" + std::to_string(i), job = request + "/0";
      auto w = stamps.find({"cl_write", request}), r = stamps.find({"cl_rx", request});
      auto a = stamps.find({"wk_job_start", job}), b = stamps.find({"wk_solve_end", job});
      if (w == stamps.end() || r == stamps.end() || a == stamps.end() || b == stamps.end()) continue;
      pipeline.push_back(((r->second - w->second) - (b->second - a->second)) * 1e-6);
    }
    std::printf("overhead (request -> final best plan, minus the plan's solve_time_s, i.e. the NLP solver's "
                "time), %zu sequential requests: median %.2f ms, p99 %.2f ms\n",
                overhead.size(), Percentile(overhead, 0.5), Percentile(overhead, 0.99));
    std::printf("pipeline overhead (request -> final best plan, minus the worker's whole RunJob: the core's "
                "parse, transcription, stages, check), %zu requests: median %.2f ms, p99 %.2f ms\n",
                pipeline.size(), Percentile(pipeline, 0.5), Percentile(pipeline, 0.99));
    if (breakdown) {
      // (label, from, to, minus the worker's own solve_time_s?) in pipeline order.
      // The critical path first (each stage ends where the next starts), then how long each
      // Write call took to return (the peer may have the sample before it returns).
      const std::vector<std::tuple<const char*, const char*, const char*, bool>> stages = {
          {"client write -> gateway reader callback", "cl_write", "gw_request_rx", false},
          {"gateway: request checks, parse, portfolio -> job Write", "gw_request_rx", "gw_job_write", false},
          {"job Write -> worker reader callback", "gw_job_write", "wk_job_rx", false},
          {"worker callback -> job loop picks it up", "wk_job_rx", "wk_job_start", false},
          {"(RunJob minus solve_time_s: parse, transcription, check)", "wk_job_start", "wk_solve_end", true},
          {"solve end -> result Write (message, plan JSON)", "wk_solve_end", "wk_result_write", false},
          {"result Write -> gateway reader callback", "wk_result_write", "gw_result_rx", false},
          {"gateway: re-verification (JSON parse + CheckPlan)", "gw_result_rx", "gw_verified", false},
          {"gateway: verified -> best plan Write", "gw_verified", "gw_best_write", false},
          {"best plan Write -> client reader callback", "gw_best_write", "cl_rx", false},
          {"(gateway's job Write call returns)", "gw_job_write", "gw_job_written", false},
          {"(worker's result WriteFinal call returns)", "wk_result_write", "wk_result_written", false},
          {"(gateway's best plan Write call returns)", "gw_best_write", "gw_best_written", false},
      };
      std::printf("breakdown (median / p99 over the requests, ms):\n");
      for (const auto& [label, from, to, minus_solve] : stages) {
        std::vector<double> d;
        for (int i = 0; i < n_overhead; ++i) {
          const std::string request = "overhead-" + std::to_string(i), job = request + "/0";
          // A trace point carries its request's id or its job's ("<request>/0").
          auto find = [&](const char* event) {
            auto it = stamps.find({event, request});
            return it != stamps.end() ? it : stamps.find({event, job});
          };
          auto a = find(from), b = find(to);
          if (a == stamps.end() || b == stamps.end()) continue;
          double ms = (b->second - a->second) * 1e-6;
          if (minus_solve) {
            const auto solve = stamps.find({"solve", request});
            if (solve != stamps.end()) ms -= solve->second * 1e-6;
          }
          d.push_back(ms);
        }
        std::printf("  %-62s %7.3f / %7.3f  (%zu)\n", label, Percentile(d, 0.5), Percentile(d, 0.99), d.size());
      }
    }
  }
  if (pin) (void)sched_setaffinity(0, sizeof(all_cpus), &all_cpus);  // the rest on the CPUs it had
#ifdef FOOTFALL_DDS_ECHO
  // Back to back, and 5 ms apart: in the pipeline the result's and the best plan's receivers
  // have been idle for the whole solve.
  for (int idle_ms : {0, 5})
    for (size_t bytes : {size_t{0}, size_t{2800}}) {
      const auto hops = BareHops(179, n_overhead, bytes, std::chrono::milliseconds(idle_ms));
      std::printf("bare DDS hop (round trip to footfall_dds_echo / 2, JobResult with %zu B of plan JSON, %d ms "
                  "apart), %zu trips: median %.3f ms, p99 %.3f ms\n",
                  bytes, idle_ms, hops.size(), Percentile(hops, 0.5), Percentile(hops, 0.99));
    }
#endif
  const std::string example = ReadFile(std::string(FOOTFALL_EXAMPLES) + "/" + throughput_example);
  if (n_throughput > 0 && example.empty()) {
    std::fprintf(stderr, "--throughput-example: cannot read %s/%s\n", FOOTFALL_EXAMPLES, throughput_example.c_str());
    return 2;
  }
  double walls[2];
  for (int planners : {1, 2}) {
    if (n_throughput <= 0) break;
    Pipeline p(181 + planners, planners);
    auto [samples, wall] = Run(p.domain, example, n_throughput, false, "tp-");
    walls[planners - 1] = wall;
    std::printf("throughput, %d planner(s): %zu %s solves in %.2f s = %.2f solves/s\n", planners, samples.size(),
                throughput_example.c_str(), wall, samples.size() / wall);
  }
  if (n_throughput > 0) std::printf("speed-up 2 vs 1 planners: %.2fx\n", walls[0] / walls[1]);
  return 0;
}
