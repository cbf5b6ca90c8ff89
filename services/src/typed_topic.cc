#include "footfall/services/typed_topic.h"

namespace footfall::services::detail {

namespace dds = eprosima::fastdds::dds;

const char* QosPolicyName(dds::QosPolicyId_t id) {
  switch (id) {
    case dds::DURABILITY_QOS_POLICY_ID: return "DURABILITY";
    case dds::DEADLINE_QOS_POLICY_ID: return "DEADLINE";
    case dds::LATENCYBUDGET_QOS_POLICY_ID: return "LATENCY_BUDGET";
    case dds::OWNERSHIP_QOS_POLICY_ID: return "OWNERSHIP";
    case dds::LIVELINESS_QOS_POLICY_ID: return "LIVELINESS";
    case dds::PARTITION_QOS_POLICY_ID: return "PARTITION";
    case dds::RELIABILITY_QOS_POLICY_ID: return "RELIABILITY";
    case dds::DESTINATIONORDER_QOS_POLICY_ID: return "DESTINATION_ORDER";
    case dds::DATAREPRESENTATION_QOS_POLICY_ID: return "DATA_REPRESENTATION";
    case dds::TYPECONSISTENCYENFORCEMENT_QOS_POLICY_ID: return "TYPE_CONSISTENCY_ENFORCEMENT";
    case dds::DISABLEPOSITIVEACKS_QOS_POLICY_ID: return "DISABLE_POSITIVE_ACKS";
    default: return "QoS policy";
  }
}

}  // namespace footfall::services::detail
