// Topic-log benchmarks (issue 15; results in BENCHMARKS.md, "Topic logs"), real processes over Fast DDS
// on domains 190-199:
//  1. recorder throughput: footfall-record on a domain where this process publishes job progress
//     (small, best effort) and job results (a plan-sized plan_json, reliable) at a given rate; the
//     messages it wrote against the ones published (loss), messages/s and MB/s, its CPU time;
//  2. size of the same stream with and without zstd;
//  3. replay timing: a recording of samples 10 ms apart replayed into another domain; the gaps a
//     subscriber sees against the recorded gaps (median and p99 of |error|);
//  4. a recorder alongside the pipeline: `footfall plan` of the ball, N times, with and without a
//     recorder on the domain (alternating), wall time per request.
// Run from the repository root after building:
//   build/bench/footfall_logs_bench [seconds per rate, default 5] [pipeline requests, default 10]
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "footfall/logs/mcap.h"
#include "footfall/logs/raw_topic.h"
#include "footfall/services/topics.h"
#include "process.h"
#include "shm_cleanup.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace std::chrono_literals;
using footfall::testing_support::Process;
using Clock = std::chrono::steady_clock;

namespace {

fs::path g_dir;

double CpuSeconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  const size_t close = s.rfind(')');
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / sysconf(_SC_CLK_TCK);
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * (v.size() - 1))];
}

struct ThroughputResult {
  size_t published_small = 0, published_large = 0, recorded_small = 0, recorded_large = 0;
  double seconds = 0, cpu_s = 0;
  uint64_t payload_bytes = 0, file_bytes = 0;
};

/// `rate` messages a second for `seconds`: 9 of 10 job progress samples, 1 of 10 a job result of
/// `plan_bytes` of plan_json, recorded with `compression`.
ThroughputResult Throughput(int domain, double rate, double seconds, size_t plan_bytes, const std::string& compression,
                            const fs::path& file) {
  std::vector<std::string> args{FOOTFALL_RECORD, "--domain", std::to_string(domain), "--out", file.string(), "--log-level", "warn"};
  if (compression == "zstd") args.push_back("--zstd");
  Process recorder(args, g_dir / ("record_" + std::to_string(domain) + ".log"));
  services::ParticipantOptions po;
  po.domain_id = domain;
  services::Participant participant(po);
  auto progress = services::MakeWriter<msg::JobProgress>(participant);
  auto results = services::MakeWriter<msg::JobResult>(participant);
  progress->WaitForMatch(10s);
  results->WaitForMatch(10s);
  std::this_thread::sleep_for(500ms);  // the recorder's readers match these writers too
  ThroughputResult r;
  msg::JobProgress p;
  p.job_id("bench/0");
  p.request_id("bench");
  p.worker_id("w1");
  msg::JobResult j;
  j.request_id("bench");
  j.plan_json(std::string(plan_bytes, 'x'));
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate));
  const auto t0 = Clock::now();
  const size_t n = static_cast<size_t>(rate * seconds);
  for (size_t i = 0; i < n; ++i) {
    std::this_thread::sleep_until(t0 + i * period);
    if (i % 10 == 9) {
      j.job_id(fmt::format("bench/{}", i));  // one instance each, unregistered once acknowledged
      if (results->WriteFinal(j)) ++r.published_large;
    } else {
      p.total_iterations(static_cast<uint32_t>(i));
      if (progress->Write(p)) ++r.published_small;
    }
  }
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::this_thread::sleep_for(1s);
  r.cpu_s = CpuSeconds(recorder.pid());
  recorder.Stop(SIGINT);
  const logs::McapReader log(file.string());
  for (const auto& m : log.messages()) {
    const std::string& topic = log.channels().at(m.channel_id).topic;
    (topic == "footfall/job_result" ? r.recorded_large : r.recorded_small) += 1;
    r.payload_bytes += m.data.size();
  }
  r.file_bytes = fs::file_size(file);
  return r;
}

/// Raw samples of one topic with their arrival times.
class Arrivals final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  Arrivals(services::Participant& participant, const logs::RawTopic& topic) : participant_(participant) {
    auto qos = topic.qos.reader;
    qos.history().depth = 1000;
    qos.resource_limits().max_samples_per_instance = 1000;
    reader_ = participant.subscriber()->create_datareader(participant.GetTopic(topic.name, topic.make_type()), qos, this);
  }
  ~Arrivals() override {
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
  }
  void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
    logs::RawSample s;
    eprosima::fastdds::dds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) {
        std::lock_guard<std::mutex> lock(mutex_);
        times_.push_back(Clock::now());
      }
  }
  std::vector<Clock::time_point> times() {
    std::lock_guard<std::mutex> lock(mutex_);
    return times_;
  }

 private:
  services::Participant& participant_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::vector<Clock::time_point> times_;
};

/// Replays 500 worker statuses 10 ms apart (a file written here) into `domain`; |gap error| in ms.
std::vector<double> ReplayGapErrors(int domain) {
  const fs::path file = g_dir / "gaps.mcap";
  {
    logs::McapWriter w(file.string());
    const uint16_t schema = w.AddSchema("footfall::msg::WorkerStatus", "omgidl", logs::FootfallIdlText());
    const uint16_t channel = w.AddChannel(schema, "footfall/worker_status", "cdr", {{"qos.reliability", "RELIABLE"}});
    msg::WorkerStatusPubSubType type;
    for (int i = 0; i < 500; ++i) {
      msg::WorkerStatus s;
      s.worker_id(fmt::format("w{}", i));  // (fmt: GCC 12 warns falsely on "w" + to_string)
      eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&s)());
      type.serialize(&s, &payload);
      w.Write(channel, 1000000000ull + i * 10000000ull, 0, std::string(reinterpret_cast<const char*>(payload.data), payload.length));
    }
    w.Close();
  }
  services::ParticipantOptions po;
  po.domain_id = domain;
  services::Participant participant(po);
  Arrivals arrivals(participant, *logs::FindTopic("footfall/worker_status"));
  Process replay({FOOTFALL_REPLAY, file.string(), "--domain", std::to_string(domain), "--delay", "1"}, g_dir / "replay.log");
  replay.Wait();
  std::this_thread::sleep_for(200ms);
  const auto t = arrivals.times();
  std::vector<double> errors;
  for (size_t i = 1; i < t.size(); ++i)
    errors.push_back(std::abs(std::chrono::duration<double, std::milli>(t[i] - t[i - 1]).count() - 10.0));
  std::printf("replay: %zu of 500 received; ", t.size());
  std::ifstream log(g_dir / "replay.log");
  std::string line, last;
  while (std::getline(log, line)) last = line;
  std::printf("replayer's own count: %s\n", last.substr(last.find("replayed")).c_str());
  return errors;
}

/// Wall time of `footfall plan` of the ball, `n` times, with a recorder on the domain or not (alternating).
void AlongsidePipeline(int domain, int n) {
  const auto args = [&](const char* b) { return std::vector<std::string>{b, "--domain", std::to_string(domain), "--log-level", "warn"}; };
  auto gateway_args = args(FOOTFALL_GATEWAY);
  gateway_args.insert(gateway_args.end(), {"--verify", "off"});
  Process gateway(gateway_args, g_dir / "gateway.log");
  auto planner_args = args(FOOTFALL_PLANNER);
  planner_args.insert(planner_args.end(), {"--id", "w1"});
  Process planner(planner_args, g_dir / "planner.log");
  std::this_thread::sleep_for(3s);
  std::vector<double> with, without;
  for (int i = 0; i < 2 * n; ++i) {
    const bool record = i % 2 == 1;
    std::unique_ptr<Process> recorder;
    if (record) {
      recorder = std::make_unique<Process>(std::vector<std::string>{FOOTFALL_RECORD, "--domain", std::to_string(domain), "--out",
                                                                    (g_dir / "alongside.mcap").string(), "--zstd"},
                                           g_dir / "alongside_record.log");
      std::this_thread::sleep_for(1s);
    }
    const auto t0 = Clock::now();
    Process client({FOOTFALL_CLIENT, "plan", "--domain", std::to_string(domain), "--problem",
                    std::string(FOOTFALL_EXAMPLES) + "/ball_throw.yaml", "--strategies", "relax", "--out",
                    (g_dir / "plan.json").string()},
                   g_dir / "client.log");
    const int code = client.Wait();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (code != 0) std::printf("  request %d failed (exit %d)\n", i, code);
    (record ? with : without).push_back(s);
    if (recorder) recorder->Stop(SIGINT);
  }
  std::printf("alongside: `footfall plan` ball_throw relax, %d requests each: without a recorder median %.3f s (min %.3f, max %.3f); "
              "with one median %.3f s (min %.3f, max %.3f)\n",
              n, Percentile(without, 0.5), Percentile(without, 0), Percentile(without, 1), Percentile(with, 0.5),
              Percentile(with, 0), Percentile(with, 1));
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
  const int requests = argc > 2 ? std::atoi(argv[2]) : 10;
  g_dir = fs::temp_directory_path() / "footfall_mcap_bench";
  fs::remove_all(g_dir);
  fs::create_directories(g_dir);
  int domain = 190;
  std::printf("recorder throughput (%.0f s per rate; 9 of 10 messages job progress ~150 B best effort, 1 of 10 a job result of 17 kB reliable):\n",
              seconds);
  for (const double rate : {80.0, 800.0, 4000.0}) {
    for (const std::string compression : {"", "zstd"}) {
      const ThroughputResult r = Throughput(domain, rate, seconds, 17000, compression, g_dir / "throughput.mcap");
      testing_support::RemoveDomainPortFiles(domain);
      ++domain;
      std::printf("  %6.0f msg/s %-5s: recorded %zu/%zu progress, %zu/%zu results; %.0f msg/s, %.2f MB/s of payload; recorder CPU %.2f s "
                  "(%.0f%% of one core); file %.2f MB (payload %.2f MB)\n",
                  rate, compression.empty() ? "none" : compression.c_str(), r.recorded_small, r.published_small, r.recorded_large,
                  r.published_large, (r.recorded_small + r.recorded_large) / r.seconds, r.payload_bytes / r.seconds / 1e6, r.cpu_s,
                  100 * r.cpu_s / (r.seconds + 1.5), r.file_bytes / 1e6, r.payload_bytes / 1e6);
    }
  }
  const std::vector<double> errors = ReplayGapErrors(domain);
  testing_support::RemoveDomainPortFiles(domain++);
  std::printf("replay timing: gaps of 10 ms, |received gap - recorded gap| over %zu gaps: median %.3f ms, p99 %.3f ms, max %.3f ms\n",
              errors.size(), Percentile(errors, 0.5), Percentile(errors, 0.99), Percentile(errors, 1.0));
  if (requests > 0) AlongsidePipeline(domain, requests);
  testing_support::RemoveDomainPortFiles(domain);
  fs::remove_all(g_dir);
  return 0;
}
