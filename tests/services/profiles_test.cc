// Footfall's deployment profiles (services/profiles.h, deploy/profiles): chosen by name with
// --profile or FOOTFALL_PROFILE, each file loads and makes a participant, `${NAME:-default}` comes
// from the environment, and the local profile's shared-memory segment is the default participant's.
// Participants on domain 220. A process loads a profile file once (its variables as they are then):
// ctest runs each case in a process of its own (tests/services/CMakeLists.txt).
#include <gtest/gtest.h>

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>

#include "footfall/services/options.h"
#include "options_test_util.h"
#include "footfall/services/participant.h"
#include "footfall/services/profiles.h"

namespace footfall::services {
namespace {

namespace rtps = eprosima::fastdds::rtps;

using test_support::Parse;
using test_support::ScopedEnv;

template <class Descriptor>
std::shared_ptr<Descriptor> Find(const eprosima::fastdds::dds::DomainParticipantQos& qos) {
  for (const auto& t : qos.transport().user_transports)
    if (auto d = std::dynamic_pointer_cast<Descriptor>(t)) return d;
  return nullptr;
}

TEST(Profiles, EnvironmentSubstitution) {
  ScopedEnv set("FOOTFALL_TEST_ADDRESS", "198.18.16.9");
  ScopedEnv unset("FOOTFALL_TEST_UNSET", nullptr);
  EXPECT_EQ(SubstituteEnvironment("<a>${FOOTFALL_TEST_ADDRESS}</a><p>${FOOTFALL_TEST_UNSET:-11811}</p>", "f"),
            "<a>198.18.16.9</a><p>11811</p>");
  EXPECT_EQ(SubstituteEnvironment("${FOOTFALL_TEST_ADDRESS:-x}", "f"), "198.18.16.9");
  EXPECT_EQ(SubstituteEnvironment("no variables $ {}", "f"), "no variables $ {}");
  try {
    (void)SubstituteEnvironment("<a>${FOOTFALL_TEST_UNSET}</a>", "file 'p.xml'");
    ADD_FAILURE() << "an unset variable was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "file 'p.xml' uses ${FOOTFALL_TEST_UNSET}, but the environment variable FOOTFALL_TEST_UNSET "
                           "is not set (${FOOTFALL_TEST_UNSET:-default} gives a default)");
  }
  EXPECT_THROW((void)SubstituteEnvironment("<a>${OPEN", "f"), std::runtime_error);
}

TEST(Profiles, ChosenByFlagOrEnvironment) {
  const ParticipantOptions local = Parse({"--profile", "local"}).ToParticipantOptions("p", Role::kPlanner);
  EXPECT_EQ(local.profile_file, ProfilesDirectory() + "/local.xml");
  EXPECT_EQ(local.profile_name, "footfall-local");
  EXPECT_TRUE(local.security_dir.empty());
  {
    ScopedEnv env("FOOTFALL_PROFILE", "lan");
    EXPECT_EQ(Parse({}).ToParticipantOptions("p", Role::kPlanner).profile_name, "footfall-lan");
    // The flag wins over the environment; --profile-name over the file's own profile.
    EXPECT_EQ(Parse({"--profile", "discovery-server"}).ToParticipantOptions("p", Role::kPlanner).profile_name,
              "footfall-discovery-server");
    EXPECT_EQ(Parse({"--profile-name", "mine"}).ToParticipantOptions("p", Role::kPlanner).profile_name, "mine");
  }
  {
    ScopedEnv no_security("FOOTFALL_SECURITY", nullptr);
    const ParticipantOptions secure = Parse({"--profile", "secure"}).ToParticipantOptions("p", Role::kGateway);
    EXPECT_EQ(secure.profile_name, "footfall-local");
    EXPECT_EQ(secure.security_dir, DefaultSecurityDirectory());
  }
  try {
    (void)Parse({"--profile", "wan"});
    ADD_FAILURE() << "an unknown profile was accepted";
  } catch (const CLI::ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("'wan' is neither a profile name (local|lan|discovery-server|secure)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Profiles, EveryProfileMakesAParticipant) {
  for (const std::string name : {"local", "lan", "discovery-server"}) {
    SCOPED_TRACE(name);
    ParticipantOptions options = Parse({"--profile", name, "--domain", "220"}).ToParticipantOptions("profiles-test", Role::kNone);
    Participant participant(options);
    EXPECT_EQ(participant.get()->get_qos().name().to_string(), "profiles-test");  // the profiles name none
  }
}

TEST(Profiles, LocalIsSharedMemoryWithTheDefaultSegmentAndDiscoveryServerPointsAtTheServer) {
  ScopedEnv server("FOOTFALL_DISCOVERY_SERVER", "198.18.16.1");
  ScopedEnv port("FOOTFALL_DISCOVERY_PORT", "11999");
  ScopedEnv interface("FOOTFALL_INTERFACE", "198.18.16.2");
  const auto local = ParticipantQosFromProfile(ProfilesDirectory() + "/local.xml", "footfall-local");
  const auto defaults = DefaultParticipantQos(ParticipantOptions{});
  ASSERT_NE(Find<rtps::SharedMemTransportDescriptor>(local), nullptr);
  EXPECT_EQ(Find<rtps::UDPv4TransportDescriptor>(local), nullptr);
  EXPECT_FALSE(local.transport().use_builtin_transports);
  EXPECT_EQ(Find<rtps::SharedMemTransportDescriptor>(local)->segment_size(),
            Find<rtps::SharedMemTransportDescriptor>(defaults)->segment_size());
  EXPECT_EQ(local.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod,
            defaults.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod);

  const auto ds = ParticipantQosFromProfile(ProfilesDirectory() + "/discovery-server.xml", "footfall-discovery-server");
  const auto& discovery = ds.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(discovery.discoveryProtocol, eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(discovery.m_DiscoveryServers.size(), 1u);
  std::ostringstream where;
  where << discovery.m_DiscoveryServers.front().metatrafficUnicastLocatorList;
  EXPECT_NE(where.str().find("198.18.16.1]:11999"), std::string::npos) << where.str();
  const auto udp = Find<rtps::UDPv4TransportDescriptor>(ds);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"198.18.16.2"});
  EXPECT_EQ(udp->receiveBufferSize, 4u << 20);
}

TEST(Profiles, AWhitelistedAddressMustBeOnARunningInterface) {
  ScopedEnv interface("FOOTFALL_INTERFACE", "198.18.16.99");  // on no interface of this host
  ParticipantOptions options = Parse({"--profile", "discovery-server", "--domain", "220"})
                                   .ToParticipantOptions("profiles-test", Role::kNone);
  try {
    Participant participant(options);
    ADD_FAILURE() << "a participant whose UDP whitelist names no running interface was made";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("UDP interface 198.18.16.99 (the profile's whitelist"), std::string::npos)
        << e.what();
  }
  auto qos = DefaultParticipantQos(ParticipantOptions{});
  EXPECT_NO_THROW(CheckWhitelistedInterfacesUp(qos));  // no whitelist
  Find<rtps::UDPv4TransportDescriptor>(qos)->interfaceWhiteList = {"127.0.0.1"};
  EXPECT_NO_THROW(CheckWhitelistedInterfacesUp(qos));
}

}  // namespace
}  // namespace footfall::services
