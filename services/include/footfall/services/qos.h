#pragma once
/// @file qos.h
/// @brief The topic table: every Footfall topic's name and its writer/reader QoS, chosen once here
///        and explained in docs/topics.md (keep the two in step).
///
/// Common to every topic:
/// - resource limits: unlimited instances and samples (Fast DDS's default max_instances is 10, which
///   would make the 11th request/job/worker fail); max_samples_per_instance = the history depth;
/// - instances: a Fast DDS 2.9 writer keeps a copy of every instance's last sample until the
///   instance is unregistered (measured: +590 kB RSS per 300 kB job result, two writers). Writers
///   must unregister instances they are done with (TypedWriter::WriteFinal for write-once
///   instances: it unregisters once the sample is acknowledged). The unregister notification is a
///   sample of the instance, so reader depths are >= 2 wherever that happens (see qos.cc);
/// - history memory: PREALLOCATED_WITH_REALLOC (DYNAMIC_* lost samples after unregistering);
/// - data sharing off (unbounded types cannot use it); synchronous publishing;
/// - reliable writers: heartbeat every 200 ms (default 3 s) so a lost last fragment of a large
///   sample is repaired quickly; a write blocks at most 1 s.

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <chrono>

namespace footfall::services {

/// Topic names ("footfall/<what>"; '/' is legal in DDS topic names).
namespace topic_names {
inline constexpr const char* kPlanRequest = "footfall/plan_request";
inline constexpr const char* kJob = "footfall/job";
inline constexpr const char* kJobProgress = "footfall/job_progress";
inline constexpr const char* kJobResult = "footfall/job_result";
inline constexpr const char* kBestPlan = "footfall/best_plan";
inline constexpr const char* kWorkerStatus = "footfall/worker_status";
inline constexpr const char* kErrorReport = "footfall/error";
inline constexpr const char* kRequestDone = "footfall/request_done";
inline constexpr const char* kCancelRequest = "footfall/cancel_request";
inline constexpr const char* kWarmStartQuery = "footfall/warmstart_query";
inline constexpr const char* kWarmStartReply = "footfall/warmstart_reply";
inline constexpr const char* kGatewayStatus = "footfall/gateway_status";
}  // namespace topic_names

/// A worker that stops asserting liveliness for this long is reported dead (on_liveliness_changed).
inline constexpr std::chrono::milliseconds kWorkerLivelinessLease{2000};
/// How often Fast DDS asserts an alive worker's liveliness (AUTOMATIC: the participant does it).
inline constexpr std::chrono::milliseconds kWorkerLivelinessAnnouncement{500};
/// How often a worker should publish its WorkerStatus (application heartbeat, heartbeat_seq + 1).
inline constexpr std::chrono::milliseconds kWorkerStatusPeriod{1000};

/// A gateway whose status is not heard for this long counts as dead (standbys take over then, and
/// clients accept its successor): short, since the takeover must come within 1 s of the death.
inline constexpr std::chrono::milliseconds kGatewayStatusLease{600};
/// How often a gateway writes its GatewayStatus (five in a row may be late before the lease lapses).
inline constexpr std::chrono::milliseconds kGatewayStatusPeriod{100};

namespace detail {
/// A Fast DDS duration of `ms` milliseconds.
eprosima::fastrtps::Duration_t ToDuration(std::chrono::milliseconds ms);
}  // namespace detail

/// @brief The QoS pair of one topic: what its writers offer and its readers request.
struct EndpointQos {
  eprosima::fastdds::dds::DataWriterQos writer;
  eprosima::fastdds::dds::DataReaderQos reader;
};

/// footfall/plan_request: RELIABLE, VOLATILE, writer KEEP_LAST 1 / reader 2 per request_id (room for
/// the request and its unregister notification). A client waits for the gateway's reader to match,
/// writes the request, writes it again if the gateway does not answer, and unregisters it when the
/// request is done.
EndpointQos PlanRequestQos();
/// footfall/job: RELIABLE, TRANSIENT_LOCAL, writer KEEP_LAST 1 / reader 2 per job_id. Transient-local
/// so a job written just before the worker's job reader matched the gateway's writer still
/// arrives; a reassignment (same job_id, attempt + 1) replaces the old one. The gateway unregisters
/// a job once its result arrived (then it is no longer sent to workers that join later).
EndpointQos JobQos();
/// footfall/job_progress: BEST_EFFORT, VOLATILE, KEEP_LAST 1 per job_id: only the newest iterate
/// matters; a lost sample is superseded by the next. The worker unregisters it when the job ends.
EndpointQos JobProgressQos();
/// footfall/job_result: RELIABLE, VOLATILE; writer KEEP_LAST 1 per job_id (written once, WriteFinal),
/// reader KEEP_LAST 4 per job_id (results of several attempts of one job, and their unregister
/// notifications, may wait to be taken).
EndpointQos JobResultQos();
/// footfall/best_plan: RELIABLE, TRANSIENT_LOCAL, writer KEEP_LAST 1 / reader 2 per request_id: a
/// client that subscribes late still receives the current best plan, and only the best one. The
/// gateway unregisters a request's plan some time after its RequestDone.
EndpointQos BestPlanQos();
/// footfall/worker_status: RELIABLE, TRANSIENT_LOCAL, writer KEEP_LAST 1 / reader 2 per worker_id,
/// liveliness AUTOMATIC with lease kWorkerLivelinessLease: a late gateway learns every worker's latest
/// status; a killed worker is reported not alive within the lease; a worker that stops cleanly
/// writes WORKER_STOPPED and unregisters.
EndpointQos WorkerStatusQos();
/// footfall/error: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 16 per request_id (several fields or jobs of
/// one request can fail at once; none may overwrite another before it is taken; a client whose
/// reader matched after the answer still gets it).
EndpointQos ErrorReportQos();
/// footfall/request_done: RELIABLE, TRANSIENT_LOCAL, writer KEEP_LAST 1 / reader 2 per request_id: a
/// worker that (re)joins learns which requests are over.
EndpointQos RequestDoneQos();
/// footfall/cancel_request: RELIABLE, VOLATILE, writer KEEP_LAST 1 / reader 2 per request_id: a
/// cancel matters only to the gateway running the request, now.
EndpointQos CancelRequestQos();

/// footfall/warmstart_query and footfall/warmstart_reply: RELIABLE, VOLATILE, writer KEEP_LAST 1 /
/// reader 2 per request_id, written once (WriteFinal). Volatile: a query is only worth answering
/// within the gateway's short window, so a late joiner has nothing to catch up on.
EndpointQos WarmStartQueryQos();
EndpointQos WarmStartReplyQos();

/// footfall/gateway_status: RELIABLE, TRANSIENT_LOCAL, writer KEEP_LAST 1 / reader 2 per gateway_id: a
/// gateway or client that starts late learns every gateway's role. Written every
/// kGatewayStatusPeriod; a gateway not heard for kGatewayStatusLease is dead (GatewayPresence).
EndpointQos GatewayStatusQos();

}  // namespace footfall::services
