#include "footfall/services/qos.h"

namespace footfall::services {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

Duration_t detail::ToDuration(std::chrono::milliseconds ms) {
  return Duration_t(static_cast<int32_t>(ms.count() / 1000), static_cast<uint32_t>((ms.count() % 1000) * 1'000'000));
}

namespace {

enum class Reliability { kReliable, kBestEffort };
enum class Durability { kVolatile, kTransientLocal };

/// The settings writers and readers share: reliability, durability, KEEP_LAST `depth` per
/// instance, unlimited instances, preallocated-with-realloc history, no data sharing.
template <class Qos>
Qos Common(Qos qos, Reliability reliability, Durability durability, int32_t depth) {
  qos.reliability().kind =
      reliability == Reliability::kReliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      durability == Durability::kTransientLocal ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  // 0 = unlimited in Fast DDS 2.9 (its default max_instances is 10).
  qos.resource_limits().max_instances = 0;
  qos.resource_limits().max_samples = 0;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().allocated_samples = 1;
  // Not DYNAMIC_*: with those, Fast DDS 2.9.1 lost every sample written after an instance was
  // unregistered (measured). Payloads grow to the largest sample seen and are then reused.
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.data_sharing().off();
  return qos;
}

/// Writer QoS shared by every topic; `depth` is KEEP_LAST per instance.
dds::DataWriterQos Writer(Reliability reliability, Durability durability, int32_t depth) {
  dds::DataWriterQos qos = Common(dds::DATAWRITER_QOS_DEFAULT, reliability, durability, depth);
  qos.reliability().max_blocking_time = Duration_t(1, 0);
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  qos.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 200'000'000);
  return qos;
}

dds::DataReaderQos Reader(Reliability reliability, Durability durability, int32_t depth) {
  return Common(dds::DATAREADER_QOS_DEFAULT, reliability, durability, depth);
}

EndpointQos Pair(Reliability reliability, Durability durability, int32_t writer_depth, int32_t reader_depth) {
  return {Writer(reliability, durability, writer_depth), Reader(reliability, durability, reader_depth)};
}

}  // namespace

// The unregister/dispose notification of an instance is a sample of that instance too. With KEEP_LAST
// 1 it evicts the instance's data sample from a reader that has not taken it yet (measured: 0 of 10
// delivered to a reader 30 ms late): reader depth >= 2 wherever instances are unregistered. On the
// writer side it would evict a sample not yet acknowledged, so TypedWriter::WriteFinal unregisters
// only after the acknowledgments; writer depth stays 1 (with depth 2, Fast DDS 2.9.1 kept the
// memory of unregistered instances: RSS 382 MB after 400 results of 300 kB, against 48 MB).

EndpointQos PlanRequestQos() { return Pair(Reliability::kReliable, Durability::kVolatile, 1, 2); }

EndpointQos JobQos() { return Pair(Reliability::kReliable, Durability::kTransientLocal, 1, 2); }

EndpointQos JobProgressQos() { return Pair(Reliability::kBestEffort, Durability::kVolatile, 1, 1); }

EndpointQos JobResultQos() { return Pair(Reliability::kReliable, Durability::kVolatile, 1, 4); }

EndpointQos BestPlanQos() { return Pair(Reliability::kReliable, Durability::kTransientLocal, 1, 2); }

EndpointQos WorkerStatusQos() {
  EndpointQos qos = Pair(Reliability::kReliable, Durability::kTransientLocal, 1, 2);
  // Offered lease <= requested lease for the two to match; equal here. Fast DDS requires the
  // announcement period < lease (and advises < 0.7 lease): 0.5 s tolerates three lost assertions.
  qos.writer.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.writer.liveliness().lease_duration = detail::ToDuration(kWorkerLivelinessLease);
  qos.writer.liveliness().announcement_period = detail::ToDuration(kWorkerLivelinessAnnouncement);
  qos.reader.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.reader.liveliness().lease_duration = detail::ToDuration(kWorkerLivelinessLease);
  return qos;
}

// No DDS liveliness: a killed gateway's AUTOMATIC liveliness (lease 0.6 s) was never reported lost
// here (only its participant's removal, 5 s later); the status is a heartbeat with a lease of its own
// (GatewayPresence).
EndpointQos GatewayStatusQos() { return Pair(Reliability::kReliable, Durability::kTransientLocal, 1, 2); }

// Transient-local: a client whose error reader matches after the gateway answered (a fast rejection)
// still gets the error; each writer releases a request's error instances when the request is over.
EndpointQos ErrorReportQos() { return Pair(Reliability::kReliable, Durability::kTransientLocal, 16, 16); }

EndpointQos RequestDoneQos() { return Pair(Reliability::kReliable, Durability::kTransientLocal, 1, 2); }

EndpointQos CancelRequestQos() { return Pair(Reliability::kReliable, Durability::kVolatile, 1, 2); }

EndpointQos WarmStartQueryQos() { return Pair(Reliability::kReliable, Durability::kVolatile, 1, 2); }

EndpointQos WarmStartReplyQos() { return Pair(Reliability::kReliable, Durability::kVolatile, 1, 2); }

}  // namespace footfall::services
