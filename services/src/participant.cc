#include "footfall/services/participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

namespace footfall::services {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

constexpr uint32_t kSocketBufferBytes = 4u << 20;        // 4 MiB (net.core.rmem_max/wmem_max here)
constexpr uint32_t kSharedMemorySegmentBytes = 4u << 20;  // per participant; ~13 samples of 300 kB

std::string ProfileLabel(const std::string& file, const std::string& name) {
  return "Fast DDS participant profile '" + name + "'" + (file.empty() ? "" : " (file '" + file + "')");
}

}  // namespace

dds::DomainParticipantQos DefaultParticipantQos(const ParticipantOptions& options) {
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  qos.name(options.name);

  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(0, 500'000'000);
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(5, 0);

  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  if (options.transport != Transport::kUdpOnly) {
    auto shm = std::make_shared<rtps::SharedMemTransportDescriptor>();
    shm->segment_size(kSharedMemorySegmentBytes);
    qos.transport().user_transports.push_back(shm);
  }
  if (options.transport != Transport::kSharedMemoryOnly) {
    auto udp = std::make_shared<rtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = kSocketBufferBytes;
    udp->receiveBufferSize = kSocketBufferBytes;
    qos.transport().user_transports.push_back(udp);
  }
  qos.transport().send_socket_buffer_size = kSocketBufferBytes;
  qos.transport().listen_socket_buffer_size = kSocketBufferBytes;
  return qos;
}

void LoadProfilesFile(const std::string& profile_file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(profile_file, ec))
    throw std::runtime_error("Fast DDS XML profiles file '" + profile_file + "' does not exist or is not a file");
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(profile_file) !=
      ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("Fast DDS XML profiles file '" + profile_file +
                             "' could not be loaded (not valid Fast DDS XML; Fast DDS logged the parse error)");
}

dds::DomainParticipantQos ParticipantQosFromProfile(const std::string& profile_file, const std::string& profile_name) {
  if (!profile_file.empty()) LoadProfilesFile(profile_file);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  factory->load_profiles();  // FASTRTPS_DEFAULT_PROFILES_FILE / DEFAULT_FASTRTPS_PROFILES.xml, once
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(profile_name, qos) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error(ProfileLabel(profile_file, profile_name) + " is not defined (no <participant profile_name=\"" +
                             profile_name + "\"> among the loaded XML profiles)");
  return qos;
}

Participant::Participant(const ParticipantOptions& options) : domain_id_(options.domain_id) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (!options.profile_name.empty()) {
    qos = ParticipantQosFromProfile(options.profile_file, options.profile_name);
  } else {
    if (!options.profile_file.empty()) LoadProfilesFile(options.profile_file);  // for writer/reader profiles
    qos = DefaultParticipantQos(options);
  }
  participant_ = factory->create_participant(static_cast<dds::DomainId_t>(options.domain_id), qos);
  if (participant_ == nullptr)
    throw std::runtime_error("Fast DDS could not create a participant on domain " + std::to_string(options.domain_id) +
                             (options.profile_name.empty() ? std::string(" with Footfall's default QoS")
                                                           : " with " + ProfileLabel(options.profile_file,
                                                                                     options.profile_name)));
  dds::PublisherQos publisher_qos = dds::PUBLISHER_QOS_DEFAULT;
  dds::SubscriberQos subscriber_qos = dds::SUBSCRIBER_QOS_DEFAULT;
  if (!options.partition.empty()) {
    publisher_qos.partition().push_back(options.partition.c_str());
    subscriber_qos.partition().push_back(options.partition.c_str());
  }
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("Fast DDS could not create the publisher/subscriber on domain " +
                             std::to_string(options.domain_id));
  }
  spdlog::debug("participant '{}' on domain {}{}{}", qos.name().to_string(), options.domain_id,
                options.profile_name.empty() ? "" : " from profile '" + options.profile_name + "'",
                options.partition.empty() ? "" : ", partition '" + options.partition + "'");
}

Participant::~Participant() {
  if (participant_ == nullptr) return;
  if (participant_->delete_contained_entities() != ReturnCode_t::RETCODE_OK)
    spdlog::warn("participant on domain {}: deleting its entities failed", domain_id_);
  if (dds::DomainParticipantFactory::get_instance()->delete_participant(participant_) != ReturnCode_t::RETCODE_OK)
    spdlog::warn("participant on domain {}: delete_participant failed", domain_id_);
}

dds::Topic* Participant::GetTopic(const std::string& name, dds::TypeSupport type) {
  std::lock_guard<std::mutex> lock(topics_mutex_);
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name())
      throw std::runtime_error("topic '" + name + "' already exists with type '" + it->second->get_type_name() +
                               "', not '" + type.get_type_name() + "'");
    return it->second;
  }
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty() && type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("Fast DDS refused to register type '" + type_name + "'");
  dds::Topic* topic = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("Fast DDS could not create topic '" + name + "' of type '" + type_name + "'");
  topics_.emplace(name, topic);
  return topic;
}

}  // namespace footfall::services
