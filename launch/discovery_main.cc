// footfall-discovery: Fast DDS's discovery server for the discovery-server profile
// (deploy/profiles/discovery-server.xml, docs/deployment.md): a participant with the SERVER
// discovery protocol, as `fastdds discovery -i 0` runs, but configured by the profile's
// "footfall-discovery-server-server" participant, so that FOOTFALL_DISCOVERY_SERVER and
// FOOTFALL_DISCOVERY_PORT set its address and UDP is kept on that interface (the fastdds tool's
// server listens on every interface with shared memory too: on one host with clients whose UDP is
// whitelisted to an interface, they never discovered each other, eProsima/Fast-DDS#3285).
// Runs until SIGINT or SIGTERM.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastrtps/utils/IPLocator.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <sstream>

#include "footfall/services/logging.h"
#include "footfall/services/participant.h"
#include "footfall/services/profiles.h"
#include "footfall/services/signals.h"

int main(int argc, char** argv) {
  using namespace footfall::services;
  namespace dds = eprosima::fastdds::dds;
  CLI::App app{"footfall-discovery: the Fast DDS discovery server of Footfall's discovery-server profile"};
  const auto named = FindNamedProfile("discovery-server");
  std::string profile_file = named ? named->file : "";
  std::string profile_name = "footfall-discovery-server-server";
  std::string log_level = "info";
  app.add_option("--profile", profile_file, "Fast DDS XML profiles file")->capture_default_str();
  app.add_option("--profile-name", profile_name, "its server participant profile")->capture_default_str();
  app.add_option("--log-level", log_level, "log level")->check(CLI::IsMember(LogLevelNames()))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  SetupLogging("footfall-discovery", log_level);
  InstallShutdownHandlers();
  dds::DomainParticipant* server = nullptr;
  try {
    const dds::DomainParticipantQos qos = ParticipantQosFromProfile(profile_file, profile_name);
    CheckWhitelistedInterfacesUp(qos);  // else it would listen on nothing (participant.h)
    server = dds::DomainParticipantFactory::get_instance()->create_participant(0, qos);
    if (server == nullptr) throw std::runtime_error("Fast DDS could not create the server participant (it logged why)");
    std::string where;
    for (const auto& locator : qos.wire_protocol().builtin.metatrafficUnicastLocatorList)
      where += (where.empty() ? "" : ", ") + eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator) + ":" +
               std::to_string(locator.port);
    std::ostringstream prefix;
    prefix << qos.wire_protocol().prefix;
    spdlog::info("discovery server {} listening on UDPv4 {}", prefix.str(), where);
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    return 2;
  }
  while (!WaitForShutdown(std::chrono::seconds(1))) {
  }
  dds::DomainParticipantFactory::get_instance()->delete_participant(server);
  spdlog::info("discovery server stopped (signal {})", ShutdownSignal());
  return 0;
}
