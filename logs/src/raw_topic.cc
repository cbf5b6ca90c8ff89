#include "footfall/logs/raw_topic.h"

#include "footfall/services/topics.h"

namespace footfall::logs {

namespace {

template <class T>
RawTopic TopicOf() {
  using Traits = services::TopicTraits<T>;
  typename Traits::PubSubType generated;
  return RawTopic{Traits::kName, generated.getName(),
                  [] { return eprosima::fastdds::dds::TypeSupport(new RawPubSubType<typename Traits::PubSubType>()); },
                  Traits::Qos()};
}

}  // namespace

const std::vector<RawTopic>& FootfallTopics() {
  static const std::vector<RawTopic> topics{
      TopicOf<msg::PlanRequest>(),   TopicOf<msg::Job>(),           TopicOf<msg::JobProgress>(),
      TopicOf<msg::JobResult>(),     TopicOf<msg::BestPlan>(),      TopicOf<msg::WorkerStatus>(),
      TopicOf<msg::ErrorReport>(),   TopicOf<msg::RequestDone>(),   TopicOf<msg::CancelRequest>(),
      TopicOf<msg::WarmStartQuery>(), TopicOf<msg::WarmStartReply>(), TopicOf<msg::GatewayStatus>()};
  return topics;
}

const RawTopic* FindTopic(const std::string& name) {
  for (const auto& t : FootfallTopics())
    if (t.name == name) return &t;
  return nullptr;
}

}  // namespace footfall::logs
