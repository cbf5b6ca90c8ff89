#include "footfall/logs/replayer.h"

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <stdexcept>
#include <thread>

#include "footfall/logs/raw_topic.h"
#include "footfall/services/signals.h"

namespace footfall::logs {

namespace dds = eprosima::fastdds::dds;

namespace {

std::string Meta(const Channel& c, const std::string& key) {
  auto it = c.metadata.find(key);
  return it == c.metadata.end() ? "" : it->second;
}

/// The topic table's writer QoS with what the channel recorded of its writer.
dds::DataWriterQos RecordedQos(const RawTopic& topic, const Channel& c) {
  dds::DataWriterQos qos = topic.qos.writer;
  const std::string reliability = Meta(c, "qos.reliability"), durability = Meta(c, "qos.durability"),
                    liveliness = Meta(c, "qos.liveliness"), lease = Meta(c, "qos.liveliness_lease_s");
  if (reliability == "RELIABLE") qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  if (reliability == "BEST_EFFORT") qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  if (durability == "VOLATILE") qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  if (durability == "TRANSIENT_LOCAL") qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  if (liveliness == "AUTOMATIC") qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  if (liveliness == "MANUAL_BY_PARTICIPANT") qos.liveliness().kind = dds::MANUAL_BY_PARTICIPANT_LIVELINESS_QOS;
  if (!lease.empty() && lease != "infinite") {
    try {
      const double s = std::stod(lease);
      if (s > 0 && s < 1e6) {
        qos.liveliness().lease_duration = eprosima::fastrtps::Duration_t(s);
        // Fast DDS needs announcements within the lease (qos.h: 0.25 of it, as the worker status's).
        qos.liveliness().announcement_period = eprosima::fastrtps::Duration_t(s / 4);
      }
    } catch (const std::exception&) {
      spdlog::warn("channel '{}': qos.liveliness_lease_s '{}' is not a number; the topic table's lease is used", c.topic, lease);
    }
  }
  return qos;
}

}  // namespace

ReplayStats Replay(services::Participant& participant, const McapReader& log, const ReplayOptions& options) {
  options.filter.Check();
  if (!(options.rate > 0)) throw std::invalid_argument("--rate must be > 0");
  ReplayStats stats;
  std::map<uint16_t, dds::DataWriter*> writers;
  for (const auto& [id, channel] : log.channels()) {
    const RawTopic* topic = FindTopic(channel.topic);
    const Schema* schema = log.SchemaOf(channel);
    if (topic == nullptr || channel.message_encoding != "cdr" || schema == nullptr || schema->name != topic->type_name) {
      spdlog::info("channel {} '{}' ({}): not a Footfall topic of this build; skipped", id, channel.topic,
                   channel.message_encoding);
      continue;
    }
    if (!options.filter.Keeps(channel.topic)) continue;
    dds::Topic* t = participant.GetTopic(topic->name, topic->make_type());
    dds::DataWriter* w = participant.publisher()->create_datawriter(t, RecordedQos(*topic, channel), nullptr);
    if (w == nullptr) throw std::runtime_error("Fast DDS could not create a writer on topic '" + topic->name + "'");
    writers[id] = w;
    stats.topics.push_back(topic->name);
  }
  if (writers.empty()) throw std::runtime_error(log.name() + ": no channel to replay (none is a Footfall topic passing the filter)");

  // The window, from the first message of the whole log.
  uint64_t first = UINT64_MAX;
  for (const auto& m : log.messages()) first = std::min(first, m.log_time);
  const uint64_t begin = first + static_cast<uint64_t>(std::max(0.0, options.start_s) * 1e9);
  const uint64_t end = options.duration_s < 0 ? UINT64_MAX : begin + static_cast<uint64_t>(options.duration_s * 1e9);
  std::vector<const Message*> window;
  for (const auto& m : log.messages())
    if (writers.count(m.channel_id) && m.log_time >= begin && m.log_time <= end) window.push_back(&m);
  std::stable_sort(window.begin(), window.end(), [](const Message* a, const Message* b) { return a->log_time < b->log_time; });

  using Clock = std::chrono::steady_clock;
  if (options.delay_s > 0) services::WaitForShutdown(std::chrono::milliseconds(static_cast<int64_t>(options.delay_s * 1000)));
  RawSample sample;
  do {
    const auto t0 = Clock::now();
    const uint64_t base = window.empty() ? 0 : window.front()->log_time;
    for (const Message* m : window) {
      if (services::ShutdownRequested()) break;
      const auto due = t0 + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(static_cast<double>(m->log_time - base) * 1e-9 / options.rate));
      // Long gaps wait on the shutdown flag (Ctrl-C ends a replay at once), the last 20 ms sleep to the point.
      if (due - Clock::now() > std::chrono::milliseconds(50) &&
          services::WaitForShutdown(std::chrono::duration_cast<std::chrono::milliseconds>(due - Clock::now()) - std::chrono::milliseconds(20)))
        break;
      std::this_thread::sleep_until(due);
      sample.bytes = m->data;
      if (!writers[m->channel_id]->write(&sample))
        spdlog::warn("topic '{}': write failed (message {})", log.channels().at(m->channel_id).topic, m->sequence);
      stats.lateness_s.push_back(std::chrono::duration<double>(Clock::now() - due).count());
      ++stats.messages;
    }
    ++stats.loops;
  } while (options.loop && !services::ShutdownRequested());

  // Reliable samples reach their readers before the writers go (at most 5 s).
  for (const auto& [id, w] : writers) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5.0));
  if (options.hold_s > 0) services::WaitForShutdown(std::chrono::milliseconds(static_cast<int64_t>(options.hold_s * 1000)));
  for (const auto& [id, w] : writers) participant.publisher()->delete_datawriter(w);
  return stats;
}

}  // namespace footfall::logs
