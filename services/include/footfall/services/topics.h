#pragma once
/// @file topics.h
/// @brief Binds each footfall::msg type to its topic name, PubSubType and QoS (qos.h), so a
///        process's main wires topics by type alone:
///
///     auto requests = MakeReader<msg::PlanRequest>(participant, {.on_sample = on_request});
///     auto jobs = MakeWriter<msg::Job>(participant);

#include <memory>

#include "footfall/idl/footfallPubSubTypes.h"
#include "footfall/services/qos.h"
#include "footfall/services/typed_topic.h"

namespace footfall::services {

/// Specialized below for every topic type.
template <class T>
struct TopicTraits;

#define FOOTFALL_TOPIC(Type, topic_name, qos_function)          \
  template <>                                                   \
  struct TopicTraits<msg::Type> {                               \
    using PubSubType = msg::Type##PubSubType;                   \
    static constexpr const char* kName = topic_name;            \
    static EndpointQos Qos() { return qos_function(); }         \
  }

FOOTFALL_TOPIC(PlanRequest, topic_names::kPlanRequest, PlanRequestQos);
FOOTFALL_TOPIC(Job, topic_names::kJob, JobQos);
FOOTFALL_TOPIC(JobProgress, topic_names::kJobProgress, JobProgressQos);
FOOTFALL_TOPIC(JobResult, topic_names::kJobResult, JobResultQos);
FOOTFALL_TOPIC(BestPlan, topic_names::kBestPlan, BestPlanQos);
FOOTFALL_TOPIC(WorkerStatus, topic_names::kWorkerStatus, WorkerStatusQos);
FOOTFALL_TOPIC(ErrorReport, topic_names::kErrorReport, ErrorReportQos);
FOOTFALL_TOPIC(RequestDone, topic_names::kRequestDone, RequestDoneQos);
FOOTFALL_TOPIC(CancelRequest, topic_names::kCancelRequest, CancelRequestQos);
FOOTFALL_TOPIC(WarmStartQuery, topic_names::kWarmStartQuery, WarmStartQueryQos);
FOOTFALL_TOPIC(WarmStartReply, topic_names::kWarmStartReply, WarmStartReplyQos);
FOOTFALL_TOPIC(GatewayStatus, topic_names::kGatewayStatus, GatewayStatusQos);

#undef FOOTFALL_TOPIC

template <class T>
using Writer = TypedWriter<T, typename TopicTraits<T>::PubSubType>;
template <class T>
using Reader = TypedReader<T, typename TopicTraits<T>::PubSubType>;

/// A writer on T's topic with the topic table's QoS.
template <class T>
std::unique_ptr<Writer<T>> MakeWriter(Participant& participant) {
  return std::make_unique<Writer<T>>(participant, TopicTraits<T>::kName, TopicTraits<T>::Qos().writer);
}

/// A reader on T's topic with the topic table's QoS.
template <class T>
std::unique_ptr<Reader<T>> MakeReader(Participant& participant, typename Reader<T>::Callbacks callbacks = {}) {
  return std::make_unique<Reader<T>>(participant, TopicTraits<T>::kName, TopicTraits<T>::Qos().reader,
                                     std::move(callbacks));
}

}  // namespace footfall::services
