// footfall-record, footfall-replay and footfall-log as a user runs them: real processes over real Fast
// DDS, each test on its own domain (170-199), files in the temporary directory's footfall_mcap_<test>.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstring>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "footfall/cito/plan/plan.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/logs/log_tool.h"
#include "footfall/logs/log_view.h"
#include "footfall/logs/mcap.h"
#include "footfall/logs/omgidl.h"
#include "footfall/logs/raw_topic.h"
#include "footfall/services/topics.h"
#include "process.h"
#include "process_test_fixture.h"

namespace fs = std::filesystem;
using namespace footfall;
using namespace std::chrono_literals;
using footfall::testing_support::Process;
using footfall::testing_support::ProcessTest;
using footfall::testing_support::ReadText;
namespace fdds = eprosima::fastdds::dds;

namespace {

class Logs : public ProcessTest {
 protected:
  Logs() : ProcessTest("footfall_mcap_") {}
  void TearDown() override {
    processes_.clear();
    CleanUp();
    if (second_domain_ != 0) testing_support::RemoveDomainPortFiles(second_domain_);
  }
  Process& Start(const std::string& name, std::vector<std::string> args) {
    processes_.push_back(std::make_unique<Process>(std::move(args), dir_ / (name + ".log")));
    return *processes_.back();
  }
  /// Runs a tool to its end; its output (stdout and stderr) in `output`; returns its exit code.
  int Run(const std::string& name, std::vector<std::string> args, std::string* output = nullptr) {
    Process p(std::move(args), dir_ / (name + ".log"));
    const int code = p.Wait();
    if (output != nullptr) *output = p.Log();
    return code;
  }
  std::vector<std::string> Recorder(const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{FOOTFALL_RECORD, "--domain", Domain(), "--out", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  /// The node check (tests/logs/node/check.js, installed by the ctest fixture logs_node_install);
  /// false if node is not installed (the caller skips then).
  bool NodeAvailable() const { return fs::exists(fs::path(FOOTFALL_MCAP_NODE_DIR) / "node_modules" / "@mcap" / "core"); }
  int NodeCheck(const fs::path& file, const fs::path& cat, std::string* output) {
    std::vector<std::string> args{FOOTFALL_NODE, (fs::path(FOOTFALL_MCAP_NODE_DIR) / "check.js").string(), file.string()};
    if (!cat.empty()) args.push_back(cat.string());
    return Run("node_" + file.stem().string(), args, output);
  }

  int second_domain_ = 0;
  std::vector<std::unique_ptr<Process>> processes_;
};

std::string Example(const std::string& name) { return std::string(FOOTFALL_EXAMPLES) + "/" + name; }

/// Raw samples of one topic as a subscriber receives them: bytes and arrival times.
class RawCollector final : public fdds::DataReaderListener {
 public:
  RawCollector(services::Participant& participant, const logs::RawTopic& topic) : participant_(participant) {
    fdds::DataReaderQos qos = topic.qos.reader;
    qos.history().depth = 256;
    qos.resource_limits().max_samples_per_instance = 256;
    reader_ = participant.subscriber()->create_datareader(participant.GetTopic(topic.name, topic.make_type()), qos, this,
                                                          fdds::StatusMask::all());
  }
  ~RawCollector() override {
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
  }
  void on_data_available(fdds::DataReader* r) override {
    logs::RawSample s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) {
        std::lock_guard<std::mutex> lock(mutex_);
        samples_.emplace_back(std::chrono::steady_clock::now(), s.bytes);
        cv_.notify_all();
      }
  }
  bool WaitFor(size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return samples_.size() >= n; });
  }
  std::vector<std::pair<std::chrono::steady_clock::time_point, std::string>> samples() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  services::Participant& participant_;
  fdds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::pair<std::chrono::steady_clock::time_point, std::string>> samples_;
};

services::ParticipantOptions OnDomain(int domain) {
  services::ParticipantOptions o;
  o.domain_id = domain;
  return o;
}

}  // namespace

// The whole story of issue 15 on one run: a real pipeline recorded (gateway, planner, client), the
// file read by the independent reader and decoded against its stored schema exactly as footfall-log
// decodes it, replayed into a fresh domain where a subscriber gets the same bytes in order and in
// time, re-solved to the same status, cost and iterations, and its plan exported.
TEST_F(Logs, RecordedPipelineRunReadsReplaysAndResolves) {
  domain_ = 170;
  second_domain_ = 171;
  const fs::path log = dir_ / "run.mcap";
  Process& recorder = Start("record", Recorder(log, {"--zstd"}));
  ASSERT_TRUE(recorder.WaitForLog("recording 12 topic(s)", 10s)) << recorder.Log();
  Process& gateway = Start("gateway", {FOOTFALL_GATEWAY, "--domain", Domain(), "--heartbeat-timeout", "1.5"});
  Process& planner = Start("planner", {FOOTFALL_PLANNER, "--domain", Domain(), "--id", "w1", "--heartbeat", "0.2"});
  ASSERT_TRUE(gateway.WaitForLog("gateway ready", 10s)) << gateway.Log();
  ASSERT_TRUE(gateway.WaitForLog("joined", 10s)) << gateway.Log();
  const fs::path plan_file = dir_ / "plan.json";
  ASSERT_EQ(Run("client", {FOOTFALL_CLIENT, "plan", "--domain", Domain(), "--problem", Example("ball_throw.yaml"),
                           "--strategies", "relax", "--out", plan_file.string(), "--timeout", "60"}),
            0) << ReadText(dir_ / "client.log");
  std::this_thread::sleep_for(300ms);  // the last samples (request done, statuses) reach the recorder
  EXPECT_EQ(recorder.Stop(SIGINT), 0) << recorder.Log();
  // The recorder reads warm-start queries but is no warm-start service: the gateway must not wait for it.
  EXPECT_EQ(gateway.Log().find("warm-start service(s) listening"), std::string::npos) << gateway.Log();
  planner.Stop(SIGTERM);
  gateway.Stop(SIGTERM);

  // What the file holds.
  const logs::McapReader reader(log.string());
  EXPECT_TRUE(reader.summary().stopped.empty()) << reader.summary().stopped;
  std::map<std::string, size_t> counts;
  for (const auto& m : reader.messages()) ++counts[reader.channels().at(m.channel_id).topic];
  // (footfall/plan_request may be missing: VOLATILE, and the client writes it as soon as it matched the
  // gateway, which can be before it matched the recorder; docs/logs.md, "What a recording misses".)
  for (const char* topic : {"footfall/job", "footfall/job_result", "footfall/best_plan",
                            "footfall/request_done", "footfall/worker_status", "footfall/gateway_status"})
    EXPECT_GE(counts[topic], 1u) << topic;
  for (const auto& [id, c] : reader.channels()) {
    EXPECT_EQ(c.message_encoding, "cdr");
    EXPECT_EQ(reader.SchemaOf(c)->encoding, "omgidl");
    EXPECT_EQ(reader.SchemaOf(c)->data, logs::IdlTextFor(logs::FootfallIdlText(), reader.SchemaOf(c)->name));
    EXPECT_EQ(c.metadata.at("qos.source"), "discovered writer") << c.topic;
  }
  const auto& best_channel = *std::find_if(reader.channels().begin(), reader.channels().end(),
                                           [](const auto& c) { return c.second.topic == "footfall/best_plan"; });
  EXPECT_EQ(best_channel.second.metadata.at("qos.durability"), "TRANSIENT_LOCAL");
  EXPECT_EQ(best_channel.second.metadata.at("qos.reliability"), "RELIABLE");
  for (const auto& m : reader.messages()) EXPECT_GT(m.publish_time, 1700000000ull * 1000000000ull);

  std::string info;
  ASSERT_EQ(Run("info", {FOOTFALL_LOG, "info", log.string()}, &info), 0) << info;
  EXPECT_NE(info.find("zstd"), std::string::npos) << info;
  EXPECT_NE(info.find("closed:      yes"), std::string::npos) << info;

  // The request, from the log.
  logs::LogView view(reader);
  std::string request_id;
  view.ForEach("footfall/job", [&](const logs::Message&, const nlohmann::ordered_json& j) { request_id = j["request_id"]; });
  ASSERT_FALSE(request_id.empty());

  // The independent reader: every message decodes against the stored schema, as footfall-log cat says.
  const fs::path cat = dir_ / "cat.jsonl";
  std::string cat_output;
  ASSERT_EQ(Run("cat", {"/bin/sh", "-c", std::string(FOOTFALL_LOG) + " cat " + log.string() + " > " + cat.string()}, &cat_output), 0)
      << cat_output;

  // cat's filters: the request's messages only, long strings cut.
  std::string filtered;
  ASSERT_EQ(Run("cat_filtered", {FOOTFALL_LOG, "cat", log.string(), "--request", request_id, "--topics", "job_result|best_plan",
                                 "--max-string", "40"},
                &filtered),
            0) << filtered;
  std::istringstream lines(filtered);
  size_t n_filtered = 0;
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(j["topic"] == "footfall/job_result" || j["topic"] == "footfall/best_plan") << line.substr(0, 200);
    EXPECT_EQ(j["message"]["request_id"], request_id);
    EXPECT_LE(j["message"]["plan_json"].get<std::string>().size(), 40u + 20u);
    ++n_filtered;
  }
  EXPECT_EQ(n_filtered, counts["footfall/job_result"] + counts["footfall/best_plan"]);
  std::string none;
  ASSERT_EQ(Run("cat_none", {FOOTFALL_LOG, "cat", log.string(), "--request", "no-such-request"}, &none), 0);
  EXPECT_TRUE(none.empty()) << none.substr(0, 200);

  // Re-solve: the same status, cost and iteration count as recorded.
  std::string resolved;
  EXPECT_EQ(Run("resolve", {FOOTFALL_REPLAY, "--resolve", request_id, log.string()}, &resolved), 0) << resolved;
  EXPECT_NE(resolved.find("MATCH"), std::string::npos) << resolved;
  EXPECT_EQ(resolved.find("MISMATCH"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("1 comparable, 1 match"), std::string::npos) << resolved;

  // Export: the best plan is the client's.
  const fs::path exported = dir_ / "exported.json";
  ASSERT_EQ(Run("export", {FOOTFALL_LOG, "export", log.string(), "--request", request_id, "--out", exported.string()}), 0)
      << ReadText(dir_ / "export.log");
  const cito::Plan a = cito::ReadPlanFile(plan_file.string()), b = cito::ReadPlanFile(exported.string());
  EXPECT_EQ(a.cost, b.cost);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  EXPECT_EQ(a.trajectory.back().q, b.trajectory.back().q);
  const fs::path csv = dir_ / "plan.csv", svg = dir_ / "plan.svg", scene = dir_ / "scene.mcap";
  ASSERT_EQ(Run("export2", {FOOTFALL_LOG, "export", log.string(), "--request", request_id, "--out", csv.string(), "--scene",
                            scene.string()}),
            0) << ReadText(dir_ / "export2.log");
  ASSERT_EQ(Run("export3", {FOOTFALL_LOG, "export", log.string(), "--request", request_id, "--out", svg.string()}), 0)
      << ReadText(dir_ / "export3.log");
  const std::string csv_text = ReadText(csv);
  EXPECT_EQ(static_cast<size_t>(std::count(csv_text.begin(), csv_text.end(), '\n')), a.trajectory.size() + 1);
  EXPECT_EQ(csv_text.rfind("t,q_", 0), 0u) << csv_text.substr(0, 80);
  EXPECT_NE(ReadText(svg).find("<svg"), std::string::npos);
  const logs::McapReader scene_reader(scene.string());
  EXPECT_EQ(scene_reader.schemas().at(1).name, "foxglove.SceneUpdate");
  EXPECT_EQ(scene_reader.messages().size(), a.trajectory.size());
  const auto first_update = nlohmann::json::parse(scene_reader.messages().front().data);
  EXPECT_EQ(first_update["entities"][1]["id"], "robot");
  EXPECT_GE(first_update["entities"][1]["lines"][0]["points"].size(), 2u);

  // Replay into another domain: the same bytes, in order, with the recorded gaps.
  {
    services::Participant participant(OnDomain(second_domain_));
    RawCollector best(participant, *logs::FindTopic("footfall/best_plan"));
    RawCollector results(participant, *logs::FindTopic("footfall/job_result"));
    RawCollector statuses(participant, *logs::FindTopic("footfall/worker_status"));
    std::string replayed;
    ASSERT_EQ(Run("replay", {FOOTFALL_REPLAY, log.string(), "--domain", std::to_string(second_domain_), "--topics",
                             "best_plan|job_result|worker_status", "--delay", "1"},
                  &replayed),
              0) << replayed;
    std::vector<const logs::Message*> recorded_status;
    for (const auto& m : reader.messages())
      if (reader.channels().at(m.channel_id).topic == "footfall/worker_status") recorded_status.push_back(&m);
    ASSERT_TRUE(statuses.WaitFor(recorded_status.size(), 5s));
    ASSERT_TRUE(best.WaitFor(counts["footfall/best_plan"], 5s));
    ASSERT_TRUE(results.WaitFor(counts["footfall/job_result"], 5s));
    const auto got = statuses.samples();
    ASSERT_EQ(got.size(), recorded_status.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].second, recorded_status[i]->data) << i;
    // Timing: the gaps as recorded (the heartbeats come every 0.2 s): the median error within 10 ms,
    // each within 150 ms (a loaded 2-core CI machine; BENCHMARKS.md has the idle numbers).
    std::vector<double> errors;
    for (size_t i = 1; i < got.size(); ++i) {
      const double recorded_gap = (recorded_status[i]->log_time - recorded_status[i - 1]->log_time) * 1e-9;
      const double replayed_gap = std::chrono::duration<double>(got[i].first - got[i - 1].first).count();
      EXPECT_NEAR(replayed_gap, recorded_gap, 0.15) << i;
      errors.push_back(std::abs(replayed_gap - recorded_gap));
    }
    ASSERT_FALSE(errors.empty());
    std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
    EXPECT_LT(errors[errors.size() / 2], 0.01);
    std::vector<std::string> recorded_best;
    for (const auto& m : reader.messages())
      if (reader.channels().at(m.channel_id).topic == "footfall/best_plan") recorded_best.push_back(m.data);
    const auto got_best = best.samples();
    ASSERT_EQ(got_best.size(), recorded_best.size());
    for (size_t i = 0; i < got_best.size(); ++i) EXPECT_EQ(got_best[i].second, recorded_best[i]) << i;
  }

  if (!NodeAvailable()) GTEST_SKIP() << "node/npm not installed: the @mcap/core check of the recording is skipped";
  std::string node;
  EXPECT_EQ(NodeCheck(log, cat, &node), 0) << node;
  EXPECT_NE(node.find("\"compared\":" + std::to_string(reader.messages().size())), std::string::npos) << node;
  EXPECT_EQ(NodeCheck(scene, "", &node), 0) << node;
}

// A recorder killed with kill -9 loses at most its open chunk (written out every --chunk-interval):
// the file it leaves reads up to its last complete record, with the tools too.
TEST_F(Logs, KilledRecorderLeavesAReadableFile) {
  domain_ = 172;
  const fs::path log = dir_ / "killed.mcap";
  Process& recorder = Start("record", Recorder(log, {"--chunk-interval", "0.2"}));
  services::Participant participant(OnDomain(domain_));
  auto writer = services::MakeWriter<msg::WorkerStatus>(participant);
  ASSERT_TRUE(writer->WaitForMatch(10s));
  msg::WorkerStatus s;
  constexpr int kSamples = 30;
  for (int i = 1; i <= kSamples; ++i) {
    // One instance each: TRANSIENT_LOCAL keeps them all for the recorder's reader, which may match
    // this writer a little after this writer matched it.
    s.worker_id("w-killed-" + std::to_string(i));
    s.heartbeat_seq(i);
    ASSERT_TRUE(writer->Write(s));
    std::this_thread::sleep_for(30ms);
  }
  std::this_thread::sleep_for(600ms);  // more than two chunk intervals
  recorder.Stop(SIGKILL);
  const logs::McapReader reader(log.string());
  EXPECT_FALSE(reader.summary().has_footer);
  EXPECT_FALSE(reader.summary().stopped.empty());
  ASSERT_EQ(reader.messages().size(), static_cast<size_t>(kSamples)) << reader.summary().stopped;
  logs::LogView view(reader);
  std::set<uint64_t> seqs;  // (the history of a late match comes instance by instance, not in write order)
  view.ForEach("footfall/worker_status", [&](const logs::Message&, const nlohmann::ordered_json& m) {
    seqs.insert(m["heartbeat_seq"].get<uint64_t>());
  });
  EXPECT_EQ(seqs.size(), static_cast<size_t>(kSamples));
  EXPECT_EQ(*seqs.rbegin(), static_cast<uint64_t>(kSamples));
  std::string info;
  EXPECT_EQ(Run("info", {FOOTFALL_LOG, "info", log.string()}, &info), 0) << info;
  EXPECT_NE(info.find("closed:      no"), std::string::npos) << info;
  EXPECT_NE(info.find("read up to there"), std::string::npos) << info;
}

// TRANSIENT_LOCAL as recorded: a subscriber that joins after the replay wrote still gets the sample;
// the same log recorded as VOLATILE gives a late joiner nothing.
TEST_F(Logs, ReplayedTransientLocalTopicsServeLateJoiners) {
  domain_ = 173;
  second_domain_ = 174;
  msg::BestPlan plan;
  plan.request_id("r-late");
  plan.revision(2);
  plan.final_plan(true);
  msg::BestPlanPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&plan)());
  ASSERT_TRUE(type.serialize(&plan, &payload));
  const std::string bytes(reinterpret_cast<const char*>(payload.data), payload.length);
  for (const std::string durability : {"TRANSIENT_LOCAL", "VOLATILE"}) {
    logs::McapWriter w((dir_ / (durability + ".mcap")).string());
    const uint16_t schema = w.AddSchema("footfall::msg::BestPlan", "omgidl", logs::FootfallIdlText());
    const uint16_t channel = w.AddChannel(schema, "footfall/best_plan", "cdr",
                                          {{"qos.reliability", "RELIABLE"}, {"qos.durability", durability}});
    w.Write(channel, 1000, 1000, bytes);
    w.Close();
  }
  Process& transient = Start("replay_tl", {FOOTFALL_REPLAY, (dir_ / "TRANSIENT_LOCAL.mcap").string(), "--domain", Domain(),
                                            "--delay", "0", "--hold", "4", "--log-level", "info"});
  Process& volatile_replay = Start("replay_v", {FOOTFALL_REPLAY, (dir_ / "VOLATILE.mcap").string(), "--domain",
                                                std::to_string(second_domain_), "--delay", "0", "--hold", "4"});
  std::this_thread::sleep_for(1500ms);  // both wrote their sample long ago (no reader then)
  services::Participant late(OnDomain(domain_)), late_v(OnDomain(second_domain_));
  std::mutex m;
  std::condition_variable cv;
  std::optional<msg::BestPlan> got, got_v;
  auto reader = services::MakeReader<msg::BestPlan>(late, {.on_sample = [&](const msg::BestPlan& b, const auto&) {
    std::lock_guard<std::mutex> lock(m);
    got = b;
    cv.notify_all();
  }});
  // A VOLATILE writer matches only readers that ask for VOLATILE (the topic table's asks TRANSIENT_LOCAL).
  fdds::DataReaderQos volatile_qos = services::BestPlanQos().reader;
  volatile_qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  auto reader_v = std::make_unique<services::Reader<msg::BestPlan>>(
      late_v, services::topic_names::kBestPlan, volatile_qos,
      services::Reader<msg::BestPlan>::Callbacks{.on_sample = [&](const msg::BestPlan& b, const auto&) {
        std::lock_guard<std::mutex> lock(m);
        got_v = b;
      }});
  {
    std::unique_lock<std::mutex> lock(m);
    EXPECT_TRUE(cv.wait_for(lock, 2s, [&] { return got.has_value(); })) << transient.Log();
  }
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->request_id(), "r-late");
  EXPECT_EQ(got->revision(), 2u);
  EXPECT_TRUE(reader_v->WaitForMatch(2s));
  std::this_thread::sleep_for(500ms);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_FALSE(got_v.has_value()) << "a VOLATILE replay served a late joiner";
  (void)volatile_replay;
}

namespace {

/// Worker statuses w0, w1, ... with log times `gap_ms` apart, in `path` (TRANSIENT_LOCAL as recorded).
void WriteStatuses(const fs::path& path, int n, int gap_ms) {
  logs::McapWriter w(path.string());
  const uint16_t schema = w.AddSchema("footfall::msg::WorkerStatus", "omgidl", logs::IdlTextFor(logs::FootfallIdlText(), "footfall::msg::WorkerStatus"));
  const uint16_t channel = w.AddChannel(schema, "footfall/worker_status", "cdr",
                                        {{"qos.reliability", "RELIABLE"}, {"qos.durability", "TRANSIENT_LOCAL"}});
  msg::WorkerStatusPubSubType type;
  for (int i = 0; i < n; ++i) {
    msg::WorkerStatus s;
    s.worker_id(fmt::format("w{}", i));
    s.heartbeat_seq(i);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&s)());
    type.serialize(&s, &payload);
    w.Write(channel, 1000000000ull + i * gap_ms * 1000000ull, 0, std::string(reinterpret_cast<const char*>(payload.data), payload.length));
  }
  w.Close();
}

}  // namespace

// --start, --duration and --rate pick and pace a window of the log; --loop starts over until SIGINT.
TEST_F(Logs, ReplayWindowRateAndLoop) {
  domain_ = 177;
  const fs::path log = dir_ / "statuses.mcap";
  WriteStatuses(log, 10, 100);  // at 0, 0.1, ..., 0.9 s
  services::Participant participant(OnDomain(domain_));
  RawCollector statuses(participant, *logs::FindTopic("footfall/worker_status"));
  const auto t0 = std::chrono::steady_clock::now();
  std::string out;
  ASSERT_EQ(Run("window", {FOOTFALL_REPLAY, log.string(), "--domain", Domain(), "--start", "0.35", "--duration", "0.3",
                           "--rate", "2", "--delay", "0.5"},
                &out),
            0) << out;
  ASSERT_TRUE(statuses.WaitFor(3, 5s));
  std::this_thread::sleep_for(200ms);
  auto got = statuses.samples();
  ASSERT_EQ(got.size(), 3u) << out;  // 0.4, 0.5 and 0.6 s
  const logs::McapReader reader(log.string());
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(got[i].second, reader.messages()[4 + i].data) << i;
  // At rate 2 the 0.1 s gaps take 0.05 s.
  EXPECT_NEAR(std::chrono::duration<double>(got[2].first - got[0].first).count(), 0.1, 0.04);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);

  Process& looping = Start("loop", {FOOTFALL_REPLAY, log.string(), "--domain", Domain(), "--duration", "0.25", "--rate", "4",
                                    "--loop", "--delay", "1"});
  ASSERT_TRUE(statuses.WaitFor(3 + 12, 10s)) << looping.Log();  // passes of w0, w1, w2
  EXPECT_EQ(looping.Stop(SIGINT), 0) << looping.Log();
  got = statuses.samples();
  // From the first w0 on (under load the first pass may come before the match): w0, w1, w2, w0, ...
  size_t first = 3;
  while (first < got.size() && got[first].second != reader.messages()[0].data) ++first;
  ASSERT_LE(first + 6, got.size());
  for (size_t i = first; i < first + 6; ++i) EXPECT_EQ(got[i].second, reader.messages()[(i - first) % 3].data) << i;
  EXPECT_NE(looping.Log().find("pass(es)"), std::string::npos) << looping.Log();

  // Ctrl-C in a long gap of the log ends the replay at once.
  const fs::path gap = dir_ / "gap.mcap";
  WriteStatuses(gap, 2, 30000);  // 30 s apart
  Process& waiting = Start("gap", {FOOTFALL_REPLAY, gap.string(), "--domain", Domain(), "--delay", "0"});
  const size_t before_gap = statuses.samples().size();
  ASSERT_TRUE(statuses.WaitFor(before_gap + 1, 5s)) << waiting.Log();
  const auto interrupted = std::chrono::steady_clock::now();
  waiting.Signal(SIGINT);
  ASSERT_TRUE(waiting.Wait(std::chrono::milliseconds(2000))) << "still waiting out the 30 s gap";
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - interrupted).count(), 2.0);
}

// --split-size and --split-duration: numbered files, each a whole MCAP file with its own schema and
// channel; together they hold every message once.
TEST_F(Logs, SplitFilesEachReadOnTheirOwn) {
  domain_ = 178;
  Process& by_size = Start("by_size", Recorder(dir_ / "size.mcap", {"--split-size", "3000", "--chunk-size", "1024"}));
  Process& by_time = Start("by_time", Recorder(dir_ / "time.mcap", {"--split-duration", "0.25"}));
  ASSERT_TRUE(by_size.WaitForLog("recording", 10s) && by_time.WaitForLog("recording", 10s));
  services::Participant participant(OnDomain(domain_));
  auto writer = services::MakeWriter<msg::WorkerStatus>(participant);
  ASSERT_TRUE(writer->WaitForMatch(10s, 2));
  constexpr int kSamples = 40;
  for (int i = 0; i < kSamples; ++i) {
    msg::WorkerStatus s;
    s.worker_id(fmt::format("split-{}", i));  // one instance each (TRANSIENT_LOCAL keeps all for a late match)
    s.host(std::string(60, 'h'));
    ASSERT_TRUE(writer->Write(s));
    std::this_thread::sleep_for(25ms);
  }
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(by_size.Stop(SIGINT), 0);
  EXPECT_EQ(by_time.Stop(SIGINT), 0);
  for (const std::string stem : {"size", "time"}) {
    size_t total = 0, files = 0;
    for (int i = 0; fs::exists(dir_ / (stem + "_" + std::to_string(i) + ".mcap")); ++i, ++files) {
      const logs::McapReader r((dir_ / (stem + "_" + std::to_string(i) + ".mcap")).string());
      EXPECT_TRUE(r.summary().has_footer) << stem << i;
      ASSERT_EQ(r.channels().size(), 1u) << stem << i;
      EXPECT_EQ(r.SchemaOf(r.channels().begin()->second)->name, "footfall::msg::WorkerStatus");
      EXPECT_FALSE(r.messages().empty()) << stem << i;
      total += r.messages().size();
    }
    EXPECT_GE(files, 3u) << stem;
    EXPECT_EQ(total, static_cast<size_t>(kSamples)) << stem;
    EXPECT_FALSE(fs::exists(dir_ / (stem + ".mcap"))) << stem;
  }
}

// The other direction: a log the MCAP project's own writer wrote (@mcap/core: zstd chunks, indexes,
// summary offsets; messages CDR-encoded by Foxglove's serializer from the whole footfall.idl) reads
// here, and its samples decode as the generated type decodes them.
TEST_F(Logs, ReadsALogTheMcapProjectsWriterWrote) {
  domain_ = 179;  // (no DDS traffic)
  if (!NodeAvailable()) GTEST_SKIP() << "node/npm not installed: no @mcap/core writer to read a log of";
  const fs::path file = dir_ / "from_node.mcap";
  std::string expected;
  ASSERT_EQ(Run("node_write", {FOOTFALL_NODE, (fs::path(FOOTFALL_MCAP_NODE_DIR) / "write.js").string(),
                               std::string(FOOTFALL_IDL_FILE), file.string()},
                &expected),
            0) << expected;
  const logs::McapReader reader(file.string());
  EXPECT_EQ(reader.summary().header_library, "@mcap/core");
  EXPECT_TRUE(reader.summary().has_footer && reader.summary().has_statistics);
  EXPECT_GT(reader.summary().chunk_count, 2u);
  EXPECT_EQ(reader.summary().compression_chunks.count("zstd"), 1u);
  ASSERT_EQ(reader.messages().size(), 20u);
  logs::LogView view(reader);
  std::istringstream lines(expected);
  msg::WorkerStatusPubSubType type;
  for (const auto& m : reader.messages()) {
    std::string line;
    ASSERT_TRUE(std::getline(lines, line));
    const auto want = nlohmann::json::parse(line);
    msg::WorkerStatus generated;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(m.data.size()));
    std::memcpy(payload.data, m.data.data(), m.data.size());
    payload.length = static_cast<uint32_t>(m.data.size());
    ASSERT_TRUE(type.deserialize(&payload, &generated));
    EXPECT_EQ(generated.worker_id(), want["worker_id"]);
    EXPECT_EQ(std::to_string(generated.heartbeat_seq()), want["heartbeat_seq"]);
    EXPECT_EQ(static_cast<int>(generated.state()), want["state"]);
    EXPECT_EQ(generated.backends().size(), want["backends"].size());
    EXPECT_EQ(generated.current_job_id(), want["current_job_id"]);
    const auto decoded = view.Decode(m);
    EXPECT_EQ(decoded["worker_id"], want["worker_id"]);
    EXPECT_EQ(std::to_string(decoded["heartbeat_seq"].get<uint64_t>()), want["heartbeat_seq"]);
    EXPECT_EQ(decoded["pid"], want["pid"]);
  }
}

// Bad files through the tools: one line naming the file and where, exit code 1, no crash.
TEST_F(Logs, ToolsNameTheFileAndTheOffsetOfBadInput) {
  domain_ = 175;
  const fs::path bad = dir_ / "bad.mcap";
  std::ofstream(bad) << "not an mcap file at all";
  std::string out;
  EXPECT_EQ(Run("info_bad", {FOOTFALL_LOG, "info", bad.string()}, &out), 1);
  EXPECT_NE(out.find("footfall-log: error: " + bad.string() + " (byte 0): not an MCAP file"), std::string::npos) << out;
  EXPECT_EQ(Run("info_missing", {FOOTFALL_LOG, "cat", (dir_ / "none.mcap").string()}, &out), 1);
  EXPECT_NE(out.find("none.mcap: no such file"), std::string::npos) << out;
  EXPECT_EQ(Run("record_none", {FOOTFALL_RECORD, "--domain", Domain(), "--out", (dir_ / "none.mcap").string(), "--topics", "nothing"}, &out), 2);
  EXPECT_NE(out.find("footfall-record: error: no Footfall topic passes the --topics / --exclude filter"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "none.mcap"));
  EXPECT_EQ(Run("record_regex", {FOOTFALL_RECORD, "--domain", Domain(), "--out", (dir_ / "r.mcap").string(), "--exclude", "("}, &out), 2);
  EXPECT_NE(out.find("regular expression '('"), std::string::npos) << out;
  // --out's directory is created (a deployment's state directory may not exist yet); where it
  // cannot be, the error names it.
  const fs::path blocked = bad / "sub" / "r.mcap";
  EXPECT_EQ(Run("record_dir", {FOOTFALL_RECORD, "--domain", Domain(), "--out", blocked.string()}, &out), 1);
  EXPECT_NE(out.find("footfall-record: error: " + blocked.string() + ": cannot create the directory " + (bad / "sub").string()),
            std::string::npos) << out;
  EXPECT_EQ(Run("replay_bad", {FOOTFALL_REPLAY, bad.string(), "--domain", Domain()}, &out), 2);
  EXPECT_NE(out.find("(byte 0): not an MCAP file"), std::string::npos) << out;
}

// The quadruped's plan out of a log (issue 14): CSV with its coordinate names, its picture, and a
// 3-D Foxglove scene (base box with its orientation, feet, legs, forces) that Foxglove's own
// schema check accepts.
TEST_F(Logs, QuadrupedPlanExportsAsCsvSvgAndA3dScene) {
  logs::LoggedPlan logged;
  logged.problem_yaml =
      "model: quadruped\nhorizon: {steps: 16, dt: 0.05}\ninitial: {base: [0, 0, 0.45]}\nfinal: {base: [0.2, 0, 0.45]}\n"
      "terrain: {boxes: [{x_min: 0.8, x_max: 1.2, y_min: -0.5, y_max: 0.5, height: 0.1}]}\n";
  logged.plan = cito::SolveCito(cito::ParseProblem(logged.problem_yaml));
  logged.source = "best_plan revision 1 of request q-1";
  ASSERT_TRUE(logged.plan.check.valid) << logged.plan.message;
  const fs::path csv = dir_ / "q.csv", svg = dir_ / "q.svg", scene = dir_ / "q_scene.mcap";
  logs::ExportPlan(logged, csv.string());
  logs::ExportPlan(logged, svg.string());
  logs::ExportScene(logged, scene.string(), 1'000'000'000);
  const std::string csv_text = ReadText(csv);
  EXPECT_EQ(csv_text.rfind("t,q_x,q_y,q_z,q_theta_x,q_theta_y,q_theta_z,q_LF_x", 0), 0u) << csv_text.substr(0, 120);
  EXPECT_NE(ReadText(svg).find("<svg"), std::string::npos);
  const logs::McapReader reader(scene.string());
  ASSERT_EQ(reader.messages().size(), logged.plan.trajectory.size());
  const auto last = nlohmann::json::parse(reader.messages().back().data);
  const auto& terrain = last["entities"][0];
  ASSERT_EQ(terrain["cubes"].size(), 2u);  // the ground and the box
  EXPECT_NEAR(terrain["cubes"][1]["size"]["z"].get<double>(), 0.1, 1e-12);
  const auto& robot = last["entities"][1];
  ASSERT_EQ(robot["cubes"].size(), 1u);
  ASSERT_EQ(robot["spheres"].size(), 4u);
  const cito::Knot& end = logged.plan.trajectory.back();
  EXPECT_NEAR(robot["cubes"][0]["pose"]["position"]["x"].get<double>(), end.q[0], 1e-12);
  EXPECT_NEAR(robot["spheres"][2]["pose"]["position"]["y"].get<double>(), end.q[6 + 3 * 2 + 1], 1e-12);  // LH's y
  // Forces: at the last knot the feet carry the last step's impulses (the robot stands).
  EXPECT_EQ(last["entities"][2]["arrows"].size(), 4u);
  std::string node;
  EXPECT_EQ(NodeCheck(scene, "", &node), 0) << node;
}
