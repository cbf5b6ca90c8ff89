#include "footfall/services/participant.h"

#include "footfall/services/profiles.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <arpa/inet.h>
#include <fcntl.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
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

/// Whether Fast DDS's shared-memory port `port` exists on this host (its segment outlives a process
/// killed with SIGKILL).
bool SharedMemoryPortExists(uint32_t port) {
  std::string name = "/";  // (appended, not "/" + ...: GCC 12 warns falsely, -Wrestrict)
  name += kSharedMemoryPortFilePrefix;
  name += std::to_string(port);
  const int fd = shm_open(name.c_str(), O_RDONLY, 0);
  if (fd < 0) return errno != ENOENT;  // e.g. EACCES: another user's port, in use
  close(fd);
  return true;
}

// The ids this process's Participants chose: Fast DDS refuses a second participant with the same
// id in one process (on any domain), and with UDP only no port file tells. Held while creating.
std::mutex g_chosen_ids_mutex;
std::set<int32_t> g_chosen_ids;

/// ParticipantIdWithFreshPorts with g_chosen_ids_mutex held.
int32_t FreshParticipantId(int domain_id, const eprosima::fastrtps::rtps::PortParameters& port) {
  const uint32_t base = port.portBase + port.domainIDGain * static_cast<uint32_t>(domain_id);
  // Stay inside the domain's port range: the next domain's ports start domainIDGain further on.
  const int32_t ids = (port.domainIDGain - port.offsetd3) / std::max<int32_t>(1, port.participantIDGain);
  for (int32_t id = 0; id < ids; ++id) {
    if (g_chosen_ids.count(id) != 0) continue;
    const uint32_t gain = port.participantIDGain * static_cast<uint32_t>(id);
    if (!SharedMemoryPortExists(base + port.offsetd1 + gain) && !SharedMemoryPortExists(base + port.offsetd3 + gain))
      return id;
  }
  return -1;
}

/// Creates the participant on `domain_id`. If `qos` leaves the participant id automatic, it takes
/// the one FreshParticipantId gives and reports it in `chosen_id` (-1 otherwise): Fast DDS would
/// take the lowest id whose ports it can open, and it resets the shared-memory port a killed
/// process left behind ("Port N Zombie. Reset the port"). A peer that wrote to the killed process
/// keeps its handle on the old segment and, unless the killed listener was blocked waiting when it
/// died, never notices: everything it sends to the new participant is lost (a client got no answer
/// from the gateway for 120 s). An id whose ports were never opened avoids the reuse (docs/topics.md
/// "Transport"). If there is none, or Fast DDS refuses it, Fast DDS chooses.
dds::DomainParticipant* CreateWithFreshPorts(int domain_id, dds::DomainParticipantQos qos, int32_t& chosen_id) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  const auto domain = static_cast<dds::DomainId_t>(domain_id);
  chosen_id = -1;
  if (qos.wire_protocol().participant_id >= 0) return factory->create_participant(domain, qos);
  std::lock_guard<std::mutex> lock(g_chosen_ids_mutex);  // choose and create as one step
  const int32_t id = FreshParticipantId(domain_id, qos.wire_protocol().port);
  if (id < 0) {
    spdlog::warn("domain {}: every participant id's shared-memory ports exist (left by killed processes?): "
                 "letting Fast DDS reuse one; `fastdds shm clean` while no Footfall process runs frees them",
                 domain_id);
    return factory->create_participant(domain, qos);
  }
  qos.wire_protocol().participant_id = id;
  if (auto* participant = factory->create_participant(domain, qos)) {
    g_chosen_ids.insert(id);
    chosen_id = id;
    return participant;
  }
  spdlog::warn("domain {}: Fast DDS refused participant id {}; letting it choose", domain_id, id);
  qos.wire_protocol().participant_id = -1;
  return factory->create_participant(domain, qos);
}

}  // namespace

void CheckWhitelistedInterfacesUp(const dds::DomainParticipantQos& qos) {
  std::set<std::string> running;  // IPv4 addresses of interfaces that are up and running
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) == 0) {
    for (const ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
      if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
      if ((i->ifa_flags & IFF_UP) == 0 || (i->ifa_flags & IFF_RUNNING) == 0) continue;
      char text[INET_ADDRSTRLEN] = {};
      inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr, text, sizeof text);
      running.insert(text);
    }
    freeifaddrs(list);
  }
  for (const auto& transport : qos.transport().user_transports) {
    const auto udp = std::dynamic_pointer_cast<rtps::UDPv4TransportDescriptor>(transport);
    if (!udp) continue;
    for (const auto& address : udp->interfaceWhiteList)
      if (running.count(address) == 0)
        throw std::runtime_error("UDP interface " + address +
                                 " (the profile's whitelist, e.g. FOOTFALL_INTERFACE) is not on an interface of this host "
                                 "that is up: Fast DDS would drop it and hear nothing (docs/deployment.md)");
  }
}

int32_t ParticipantIdWithFreshPorts(int domain_id, const eprosima::fastrtps::rtps::PortParameters& port) {
  std::lock_guard<std::mutex> lock(g_chosen_ids_mutex);
  return FreshParticipantId(domain_id, port);
}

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
  static std::mutex loaded_mutex;
  static std::set<std::string> loaded;  // Fast DDS refuses a profile name loaded twice from a string
  std::lock_guard<std::mutex> lock(loaded_mutex);
  if (loaded.count(profile_file) != 0) return;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(profile_file, ec))
    throw std::runtime_error("Fast DDS XML profiles file '" + profile_file + "' does not exist or is not a file");
  std::ifstream in(profile_file);
  const std::string xml =
      SubstituteEnvironment({std::istreambuf_iterator<char>(in), {}}, "Fast DDS XML profiles file '" + profile_file + "'");
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_string(xml.c_str(), xml.size()) !=
      ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("Fast DDS XML profiles file '" + profile_file +
                             "' could not be loaded (not valid Fast DDS XML; Fast DDS logged the parse error)");
  loaded.insert(profile_file);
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
  dds::DomainParticipantQos qos;
  if (!options.profile_name.empty()) {
    qos = ParticipantQosFromProfile(options.profile_file, options.profile_name);
    if (qos.name() == dds::PARTICIPANT_QOS_DEFAULT.name()) qos.name(options.name);  // the profile names none
  } else {
    if (!options.profile_file.empty()) LoadProfilesFile(options.profile_file);  // for writer/reader profiles
    qos = DefaultParticipantQos(options);
  }
  if (!options.security_dir.empty()) AddSecurityProperties(qos, options.security_dir, options.role);
  CheckWhitelistedInterfacesUp(qos);
  participant_ = CreateWithFreshPorts(options.domain_id, qos, chosen_id_);
  if (participant_ == nullptr)
    throw std::runtime_error("Fast DDS could not create a participant on domain " + std::to_string(options.domain_id) +
                             (options.profile_name.empty() ? std::string(" with Footfall's default QoS")
                                                           : " with " + ProfileLabel(options.profile_file,
                                                                                     options.profile_name)) +
                             (options.security_dir.empty() ? std::string()
                                                           : " and the " + RoleName(options.role) +
                                                                 " credentials of --security " + options.security_dir +
                                                                 " (Fast DDS logged why)"));
  dds::PublisherQos publisher_qos = dds::PUBLISHER_QOS_DEFAULT;
  dds::SubscriberQos subscriber_qos = dds::SUBSCRIBER_QOS_DEFAULT;
  if (!options.partition.empty()) {
    publisher_qos.partition().push_back(options.partition.c_str());
    subscriber_qos.partition().push_back(options.partition.c_str());
  }
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    Destroy();
    throw std::runtime_error("Fast DDS could not create the publisher/subscriber on domain " +
                             std::to_string(options.domain_id));
  }
  spdlog::debug("participant '{}' on domain {}{}{}", qos.name().to_string(), options.domain_id,
                options.profile_name.empty() ? "" : " from profile '" + options.profile_name + "'",
                options.partition.empty() ? "" : ", partition '" + options.partition + "'");
}

Participant::~Participant() { Destroy(); }

void Participant::Destroy() {
  if (participant_ == nullptr) return;
  if (participant_->delete_contained_entities() != ReturnCode_t::RETCODE_OK)
    spdlog::warn("participant on domain {}: deleting its entities failed", domain_id_);
  if (dds::DomainParticipantFactory::get_instance()->delete_participant(participant_) != ReturnCode_t::RETCODE_OK)
    spdlog::warn("participant on domain {}: delete_participant failed", domain_id_);
  participant_ = nullptr;
  if (chosen_id_ >= 0) {  // after Fast DDS released it
    std::lock_guard<std::mutex> lock(g_chosen_ids_mutex);
    g_chosen_ids.erase(chosen_id_);
  }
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
