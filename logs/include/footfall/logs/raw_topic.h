#pragma once
/// @file raw_topic.h
/// @brief Footfall's topics as raw CDR bytes: a DDS type that carries a sample's serialized payload
///        exactly as on the wire (the 4-byte encapsulation header included), under the same type name,
///        key kind and instance keys as the generated type, so the recorder stores what it received
///        and the replayer writes back the very same bytes.

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "footfall/services/participant.h"
#include "footfall/services/qos.h"

namespace footfall::logs {

/// One sample's serialized payload: encapsulation header, then the CDR body.
struct RawSample {
  std::string bytes;
};

/// @brief A TopicDataType of RawSample standing in for the fastddsgen type `Generated`'s PubSubType:
/// same name, same key kind, same instance handles (computed by decoding the bytes with the generated
/// type, through services::KeySafePubSubType, which is safe from several threads).
template <class GeneratedPubSubType>
class RawPubSubType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  using Generated = typename GeneratedPubSubType::type;
  RawPubSubType() {
    setName(generated_.getName());
    m_typeSize = generated_.m_typeSize;
    m_isGetKeyDefined = generated_.m_isGetKeyDefined;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& raw = *static_cast<const RawSample*>(data);
    if (raw.bytes.size() < 4 || raw.bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, raw.bytes.data(), raw.bytes.size());
    payload->length = static_cast<uint32_t>(raw.bytes.size());
    payload->encapsulation = raw.bytes[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    auto& raw = *static_cast<RawSample*>(data);
    raw.bytes.assign(reinterpret_cast<const char*>(payload->data), payload->length);
    return true;
  }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<const RawSample*>(data)->bytes.size()); };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override {
    if (!m_isGetKeyDefined) return false;
    const auto& raw = *static_cast<const RawSample*>(data);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(raw.bytes.size()));
    std::memcpy(payload.data, raw.bytes.data(), raw.bytes.size());
    payload.length = static_cast<uint32_t>(raw.bytes.size());
    Generated sample;
    services::KeySafePubSubType<GeneratedPubSubType> generated;  // its own buffers: no shared state
    if (!generated.deserialize(&payload, &sample)) return false;
    return generated.getKey(&sample, handle, force_md5);
  }

 private:
  GeneratedPubSubType generated_;
};

/// @brief One Footfall topic as the recorder and the replayer see it.
struct RawTopic {
  std::string name;       ///< "footfall/job"
  std::string type_name;  ///< "footfall::msg::Job"
  std::function<eprosima::fastdds::dds::TypeSupport()> make_type;  ///< a RawPubSubType of it
  services::EndpointQos qos;  ///< the topic table's (services/qos.h)
};

/// Every topic of services/topics.h, in the order of its table.
const std::vector<RawTopic>& FootfallTopics();
/// The topic named `name`, or nullptr.
const RawTopic* FindTopic(const std::string& name);

/// The IDL text of idl/footfall.idl as it was at build time (the schema the recorder stores).
const std::string& FootfallIdlText();

}  // namespace footfall::logs
