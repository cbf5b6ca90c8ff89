#pragma once
/// @file participant.h
/// @brief One DomainParticipant per process: built from Footfall's defaults or from a Fast DDS XML
///        profile, owned RAII together with its publisher, subscriber and topics.
///
/// Defaults (used when no profile name is given), see docs/topics.md "Transport":
/// - transports: shared memory (same host, large samples without the UDP stack) and UDPv4 with
///   4 MiB send/receive socket buffers (TOOLCHAIN.md: 200 kB samples over UDP took 5.8 ms median with
///   default buffers, ~330 us with 4 MiB); shared-memory segment 4 MiB so several 300 kB samples can
///   be in flight from one participant;
/// - discovery: participant announcements every 0.5 s (TOOLCHAIN.md: matched in <= 82 ms in 16/16
///   runs, instead of sometimes waiting ~3 s for the next default announcement); participant lease 5 s.
///
/// With a profile, the profile's participant QoS is used as written (only the domain id, and the name
/// if the profile gives none, come from ParticipantOptions): a deliberate XML file wins over these
/// defaults. Footfall's own profiles (deploy/profiles, profiles.h) spell these defaults per deployment.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastrtps/utils/md5.h>
#include <spdlog/spdlog.h>

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "footfall/services/security.h"

namespace footfall::services {

/// @brief A fastddsgen PubSubType whose instance-key computation is safe from several threads and
/// for keys of any length.
///
/// The generated getKey() serializes the key into member buffers (m_keyBuffer, m_md5) of the one
/// TypeSupport that every writer and reader of the type in a participant shares. Concurrent key
/// computations (a write on an application thread while a Fast DDS receive thread computes the key
/// of a received sample) then corrupt each other's instance handle (measured on the bare type: up
/// to 2,465 wrong handles of 80,000 with 4 threads). Its buffer also holds 255 bytes per key string:
/// a longer key threw, and Fast DDS aborted on the handle it never got. This one computes the same
/// handle (MD5 of the big-endian CDR key, as the generated code and the RTPS specification do for
/// keys that may exceed 16 bytes) in a buffer of its own, sized for the sample: no shared state, and
/// a key of any length gets its handle, so that an over-long id reaches the service that refuses it
/// by name (services/ids.h) instead of aborting the process.
template <class PubSubType>
class KeySafePubSubType final : public PubSubType {
 public:
  using Type = typename PubSubType::type;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override {
    if (!this->m_isGetKeyDefined) return false;
    const Type& sample = *static_cast<const Type*>(data);
    // The key is part of the sample: its whole serialized size bounds the key's.
    std::vector<char> buffer(Type::getCdrSerializedSize(sample) + 8);
    try {
      eprosima::fastcdr::FastBuffer fast_buffer(buffer.data(), buffer.size());
      eprosima::fastcdr::Cdr ser(fast_buffer, eprosima::fastcdr::Cdr::BIG_ENDIANNESS);
      sample.serializeKey(ser);
      const auto length = static_cast<::MD5::size_type>(ser.getSerializedDataLength());
      if (force_md5 || Type::getKeyMaxCdrSerializedSize() > 16) {
        ::MD5 md5;
        md5.init();
        md5.update(buffer.data(), length);
        md5.finalize();
        for (size_t i = 0; i < 16; ++i) handle->value[i] = md5.digest[i];
      } else {
        for (size_t i = 0; i < 16; ++i) handle->value[i] = static_cast<eprosima::fastrtps::rtps::octet>(buffer[i]);
      }
      return true;
    } catch (const std::exception& e) {
      spdlog::error("type '{}': cannot compute the instance key: {}", this->getName(), e.what());
      return false;
    }
  }
};

/// Which transports a default participant uses (ignored with a profile).
enum class Transport {
  kSharedMemoryAndUdp,  ///< default: shared memory between processes of one host, UDPv4 to other hosts
  kSharedMemoryOnly,    ///< one host only
  kUdpOnly,             ///< e.g. to exercise the UDP path on one host
};

/// @brief How to create the process's participant.
struct ParticipantOptions {
  int domain_id = 0;          ///< DDS domain (0..232 with the default port mapping)
  std::string name = "footfall";  ///< participant name seen by discovery tools (a profile's own name wins)
  std::string profile_file;   ///< Fast DDS XML profiles file to load; empty: none
  /// Participant profile to use (from profile_file or from profiles Fast DDS already loaded, e.g.
  /// FASTRTPS_DEFAULT_PROFILES_FILE); empty: Footfall's defaults above.
  std::string profile_name;
  Transport transport = Transport::kSharedMemoryAndUdp;
  /// DDS partition of the participant's publisher and subscriber (also with a profile): endpoints
  /// only match within the same partition, so separate pipelines (or test runs) can share a
  /// domain. Empty: the default partition.
  std::string partition;
  /// Directory of DDS Security credentials (security.h); empty: no security. With a profile too.
  std::string security_dir;
  Role role = Role::kNone;  ///< whose credentials in security_dir this participant presents
};

/// Footfall's default participant QoS (transports, buffers, discovery timing) for `options`.
eprosima::fastdds::dds::DomainParticipantQos DefaultParticipantQos(const ParticipantOptions& options);

/// Loads `profile_file` (if not empty) and returns the participant QoS of `profile_name`.
/// @throws std::runtime_error naming the file if it does not exist or does not parse, and naming the
///         profile if no participant profile of that name is loaded.
eprosima::fastdds::dds::DomainParticipantQos ParticipantQosFromProfile(const std::string& profile_file,
                                                                       const std::string& profile_name);

/// Fast DDS's shared-memory transport names port N's segment "fastrtps_port<N>" (its default
/// domain name "fastrtps"); N is the RTPS port number.
inline constexpr const char* kSharedMemoryPortFilePrefix = "fastrtps_port";

/// The lowest participant id on `domain_id` (with the port mapping `port`) for which neither unicast
/// port (metatraffic, user) exists as a shared-memory port on this host, i.e. no process, live or
/// killed, has opened them since the last `fastdds shm clean`, and no Participant of this process
/// holds it; -1 if every id in the domain's port range is taken. Participant uses it whenever the
/// QoS leaves the id automatic (participant.cc says why).
int32_t ParticipantIdWithFreshPorts(int domain_id, const eprosima::fastrtps::rtps::PortParameters& port);

/// Checks that every address in the interface whitelists of `qos`'s UDPv4 transports is on an
/// interface of this host that is up and running. Fast DDS 2.9 drops a whitelisted address whose
/// interface is not, logs "All whitelist interfaces were filtered out" and keeps a transport that
/// hears nothing for the participant's whole life (measured: a host started before its link came
/// up never joined; docs/deployment.md). Participant calls it, so that such a process exits and its
/// supervisor (footfall-launch, systemd) restarts it once the network is up.
/// @throws std::runtime_error naming the address.
void CheckWhitelistedInterfacesUp(const eprosima::fastdds::dds::DomainParticipantQos& qos);

/// Loads a Fast DDS XML profiles file (idempotent for the same file), its `${NAME}` / `${NAME:-default}`
/// replaced from the environment first (SubstituteEnvironment, profiles.h).
/// @throws std::runtime_error naming the file if it is missing or does not parse, and the variable if
///         one it uses is unset.
void LoadProfilesFile(const std::string& profile_file);

/// @brief The process's DomainParticipant with one Publisher and one Subscriber.
///
/// Deleting it deletes every entity it contains. Typed writers and readers (typed_topic.h) hold a
/// reference to it and must be destroyed before it (declare the Participant first in `main`).
class Participant {
 public:
  /// @throws std::runtime_error if the profile is unknown, its file is missing, or Fast DDS refuses
  ///         to create the participant (message names domain and profile).
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain_id() const { return domain_id_; }

  /// Registers PubSubType's type (once, wrapped in KeySafePubSubType) and returns the topic `name` of
  /// that type (created once and shared by every writer and reader of this participant).
  /// @throws std::runtime_error if `name` already exists with another type.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name) {
    return GetTopic(name, eprosima::fastdds::dds::TypeSupport(new KeySafePubSubType<PubSubType>()));
  }
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name, eprosima::fastdds::dds::TypeSupport type);

 private:
  int domain_id_ = 0;
  int32_t chosen_id_ = -1;  ///< the participant id ParticipantIdWithFreshPorts gave it; -1: Fast DDS chose
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::mutex topics_mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;

  /// Deletes the participant and everything in it, and gives its chosen id back.
  void Destroy();
};

}  // namespace footfall::services
