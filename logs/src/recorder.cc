#include "footfall/logs/recorder.h"
#include "footfall/logs/omgidl.h"
#include "footfall/services/signals.h"

#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>

namespace footfall::logs {

namespace dds = eprosima::fastdds::dds;

void TopicFilter::Check() const {
  for (const auto* list : {&topics, &exclude})
    for (const auto& e : *list) try {
        std::regex re(e);
      } catch (const std::regex_error& err) {
        throw std::invalid_argument("regular expression '" + e + "': " + err.what());
      }
}

bool TopicFilter::Keeps(const std::string& topic) const {
  auto any = [&](const std::vector<std::string>& list) {
    for (const auto& e : list)
      if (std::regex_search(topic, std::regex(e))) return true;
    return false;
  };
  return (topics.empty() || any(topics)) && !any(exclude);
}

namespace {

uint64_t Nanoseconds(const eprosima::fastrtps::rtps::Time_t& t) {
  const int64_t ns = t.to_ns();
  return ns > 0 ? static_cast<uint64_t>(ns) : 0;
}

uint64_t NowNs() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

const char* ReliabilityName(dds::ReliabilityQosPolicyKind k) {
  return k == dds::RELIABLE_RELIABILITY_QOS ? "RELIABLE" : "BEST_EFFORT";
}
const char* DurabilityName(dds::DurabilityQosPolicyKind k) {
  switch (k) {
    case dds::VOLATILE_DURABILITY_QOS: return "VOLATILE";
    case dds::TRANSIENT_LOCAL_DURABILITY_QOS: return "TRANSIENT_LOCAL";
    case dds::TRANSIENT_DURABILITY_QOS: return "TRANSIENT";
    case dds::PERSISTENT_DURABILITY_QOS: return "PERSISTENT";
  }
  return "VOLATILE";
}
const char* LivelinessName(dds::LivelinessQosPolicyKind k) {
  switch (k) {
    case dds::AUTOMATIC_LIVELINESS_QOS: return "AUTOMATIC";
    case dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS: return "MANUAL_BY_PARTICIPANT";
    case dds::MANUAL_BY_TOPIC_LIVELINESS_QOS: return "MANUAL_BY_TOPIC";
  }
  return "AUTOMATIC";
}
std::string Seconds(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite) return "infinite";
  return std::to_string(static_cast<double>(d.seconds) + d.nanosec * 1e-9);
}

/// The channel metadata of a writer's QoS (the keys footfall-replay reads back).
std::map<std::string, std::string> QosMetadata(const eprosima::fastrtps::WriterQos& q) {
  return {{"qos.reliability", ReliabilityName(q.m_reliability.kind)},
          {"qos.durability", DurabilityName(q.m_durability.kind)},
          {"qos.liveliness", LivelinessName(q.m_liveliness.kind)},
          {"qos.liveliness_lease_s", Seconds(q.m_liveliness.lease_duration)},
          {"qos.ownership", q.m_ownership.kind == dds::EXCLUSIVE_OWNERSHIP_QOS ? "EXCLUSIVE" : "SHARED"},
          {"qos.source", "discovered writer"}};
}

}  // namespace

/// The DDS side: one raw reader per topic, and the participant's discovery listener.
class Recorder::Listeners final : public dds::DomainParticipantListener {
 public:
  explicit Listeners(Recorder& owner) : owner_(owner) {}

  class Reader final : public dds::DataReaderListener {
   public:
    Reader(Recorder& owner, size_t topic) : owner_(owner), topic_(topic) {}
    void on_data_available(dds::DataReader* reader) override {
      RawSample raw;
      dds::SampleInfo info;
      while (reader->take_next_sample(&raw, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;  // instance notifications (unregister, dispose) carry no sample
        Queued q{topic_, Nanoseconds(info.reception_timestamp), Nanoseconds(info.source_timestamp), std::move(raw.bytes)};
        if (q.log_time == 0) q.log_time = NowNs();
        {
          std::lock_guard<std::mutex> lock(owner_.mutex_);
          if (owner_.stopping_) return;
          owner_.queue_.push_back(std::move(q));
        }
        owner_.queued_.notify_one();
      }
    }
    void on_requested_incompatible_qos(dds::DataReader*, const dds::RequestedIncompatibleQosStatus&) override {
      spdlog::warn("topic '{}': a writer offers QoS this recorder's reader cannot match; its samples are not recorded",
                   FootfallTopics()[topic_].name);
    }
    void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
      spdlog::warn("topic '{}': {} sample(s) lost so far", FootfallTopics()[topic_].name, s.total_count);
    }

   private:
    Recorder& owner_;
    size_t topic_;
  };

  void on_publisher_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    const std::string topic = info.info.topicName().to_string();
    std::lock_guard<std::mutex> lock(owner_.mutex_);
    if (!owner_.qos_.count(topic)) owner_.qos_[topic] = QosMetadata(info.info.m_qos);
  }

  std::vector<std::unique_ptr<Reader>> readers;
  std::vector<dds::DataReader*> entities;

 private:
  Recorder& owner_;
};

std::string Recorder::FileName(const RecorderOptions& options, int index) {
  if (options.split_size == 0 && options.split_duration_s <= 0) return options.out;
  std::filesystem::path p(options.out);
  const std::string ext = p.has_extension() ? p.extension().string() : ".mcap";
  return (p.parent_path() / (p.stem().string() + "_" + std::to_string(index) + ext)).string();
}

Recorder::Recorder(services::Participant& participant, RecorderOptions options)
    : participant_(participant), options_(std::move(options)), listeners_(std::make_unique<Listeners>(*this)) {
  options_.filter.Check();
  if (topics().empty()) throw std::invalid_argument("no Footfall topic passes the --topics / --exclude filter");
  // Its directory is created as the gateway's --state-dir is: a deployment's state directory may not
  // exist yet when the recorder, started first to hear every writer, opens its file.
  const std::filesystem::path dir = std::filesystem::path(options_.out).parent_path();
  std::error_code ec;
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  if (ec) throw McapError(options_.out + ": cannot create the directory " + dir.string() + ": " + ec.message());
  OpenFile();  // fails before any DDS entity exists if the file cannot be created
  participant_.get()->set_listener(listeners_.get(), dds::StatusMask::none());
  try {
    CreateReaders();
  } catch (...) {  // no DDS entity may keep pointing at this half-built recorder
    for (dds::DataReader* r : listeners_->entities) participant_.subscriber()->delete_datareader(r);
    participant_.get()->set_listener(nullptr);
    throw;
  }
  writer_thread_ = std::thread([this] { WriterLoop(); });
}

void Recorder::CreateReaders() {
  const auto& topics = FootfallTopics();
  for (size_t i = 0; i < topics.size(); ++i) {
    if (!options_.filter.Keeps(topics[i].name)) continue;
    dds::DataReaderQos qos = topics[i].qos.reader;
    // The writers' reliability and durability (what the topic table offers), a deep history.
    qos.reliability().kind = topics[i].qos.writer.reliability().kind;
    qos.durability().kind = topics[i].qos.writer.durability().kind;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 256;
    qos.resource_limits().max_samples_per_instance = 256;
    qos.liveliness() = dds::LivelinessQosPolicy();  // infinite lease: matches every writer's
    dds::Topic* topic = participant_.GetTopic(topics[i].name, topics[i].make_type());
    auto listener = std::make_unique<Listeners::Reader>(*this, i);
    dds::DataReader* reader = participant_.subscriber()->create_datareader(topic, qos, listener.get(), dds::StatusMask::all());
    if (reader == nullptr) throw std::runtime_error("Fast DDS could not create a reader on topic '" + topics[i].name + "'");
    listeners_->readers.push_back(std::move(listener));
    listeners_->entities.push_back(reader);
  }
}

Recorder::~Recorder() {
  try {
    Stop();
  } catch (const std::exception& e) {
    spdlog::error("recorder: {}", e.what());
  }
}

std::vector<std::string> Recorder::topics() const {
  std::vector<std::string> out;
  for (const auto& t : FootfallTopics())
    if (options_.filter.Keeps(t.name)) out.push_back(t.name);
  return out;
}

RecorderStats Recorder::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void Recorder::OpenFile() {
  McapWriterOptions o;
  o.compression = options_.compression;
  o.chunk_size = options_.chunk_size;
  const std::string name = FileName(options_, file_index_);
  file_ = std::make_unique<McapWriter>(name, o);
  schemas_.clear();
  channels_.clear();
  file_first_time_ = 0;
  std::lock_guard<std::mutex> lock(mutex_);
  stats_.files.push_back(name);
}

void Recorder::Write(const Queued& q) {
  const bool by_size = options_.split_size > 0 && file_->file_bytes() + file_->open_chunk_bytes() >= options_.split_size;
  const bool by_time = options_.split_duration_s > 0 && file_first_time_ != 0 &&
                       q.log_time >= file_first_time_ + static_cast<uint64_t>(options_.split_duration_s * 1e9);
  if ((by_size || by_time) && file_->message_count() > 0) {
    file_->Close();
    ++file_index_;
    OpenFile();
  }
  if (file_first_time_ == 0) file_first_time_ = q.log_time;
  const RawTopic& topic = FootfallTopics()[q.topic];
  auto channel = channels_.find(q.topic);
  if (channel == channels_.end()) {
    auto schema = schemas_.find(topic.type_name);
    if (schema == schemas_.end())
      schema = schemas_.emplace(topic.type_name, file_->AddSchema(topic.type_name, "omgidl", IdlTextFor(FootfallIdlText(), topic.type_name))).first;
    std::map<std::string, std::string> metadata;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (auto it = qos_.find(topic.name); it != qos_.end()) metadata = it->second;
    }
    if (metadata.empty()) {  // no discovery seen for it (cannot happen before a match; kept safe)
      const auto& w = topic.qos.writer;
      metadata = {{"qos.reliability", ReliabilityName(w.reliability().kind)},
                  {"qos.durability", DurabilityName(w.durability().kind)},
                  {"qos.liveliness", LivelinessName(w.liveliness().kind)},
                  {"qos.liveliness_lease_s", Seconds(w.liveliness().lease_duration)},
                  {"qos.ownership", "SHARED"},
                  {"qos.source", "topic table"}};
    }
    metadata["qos.history_depth"] = std::to_string(topic.qos.writer.history().depth);
    metadata["dds.type_name"] = topic.type_name;
    channel = channels_.emplace(q.topic, file_->AddChannel(schema->second, topic.name, "cdr", metadata)).first;
  }
  file_->Write(channel->second, q.log_time, q.publish_time, q.bytes);
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.messages;
  stats_.payload_bytes += q.bytes.size();
  ++stats_.per_topic[topic.name];
}

void Recorder::WriterLoop() {
  using Clock = std::chrono::steady_clock;
  const auto interval = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.chunk_interval_s));
  Clock::time_point chunk_opened{};
  try {
    for (;;) {
      std::deque<Queued> batch;
      bool stopping = false;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        if (queue_.empty() && !stopping_)
          queued_.wait_for(lock, file_->open_chunk_bytes() > 0 ? interval / 4 : std::chrono::seconds(1),
                           [&] { return !queue_.empty() || stopping_; });
        batch.swap(queue_);
        stopping = stopping_;
      }
      for (const auto& q : batch) {
        if (file_->open_chunk_bytes() == 0) chunk_opened = Clock::now();
        Write(q);
      }
      if (file_->open_chunk_bytes() > 0 && Clock::now() - chunk_opened >= interval) file_->CloseChunk();
      if (stopping && batch.empty()) break;
    }
  } catch (...) {
    writer_error_ = std::current_exception();
    spdlog::error("recorder: writing {} failed; recording stops", file_->path());
    services::RequestShutdown();  // footfall-record's main then stops, and Stop() reports the error
  }
}

void Recorder::Stop() {
  if (stopped_) return;
  stopped_ = true;
  for (dds::DataReader* r : listeners_->entities) {
    r->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(r);
  }
  listeners_->entities.clear();
  participant_.get()->set_listener(nullptr);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  queued_.notify_one();
  if (writer_thread_.joinable()) writer_thread_.join();
  if (writer_error_) std::rethrow_exception(writer_error_);
  file_->Close();
}

}  // namespace footfall::logs
