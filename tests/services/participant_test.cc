// Participant creation from Fast DDS XML profiles: a named profile is used; an unknown profile
// name, a missing file or an unparsable file is a std::runtime_error that names it.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "dds_test_util.h"
#include "footfall/services/participant.h"
#include "process.h"
#include "process_test_fixture.h"

namespace footfall::services {
namespace {

namespace fs = std::filesystem;

constexpr const char* kProfiles = R"(<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="footfall_test_participant">
    <rtps>
      <name>footfall-test-from-profile</name>
    </rtps>
  </participant>
</profiles>
)";

class ParticipantTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / test::UniquePartition("profiles");
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }
  ParticipantOptions Options(const std::string& file, const std::string& profile) {
    ParticipantOptions options;
    options.domain_id = test::kDomainBase + 9;
    options.partition = test::UniquePartition("participant");
    options.profile_file = file;
    options.profile_name = profile;
    return options;
  }
  fs::path dir_;
};

/// Runs `create` and returns the message of the std::runtime_error it must throw.
template <class F>
std::string RuntimeErrorOf(F&& create) {
  try {
    create();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error thrown";
  return "";
}

TEST_F(ParticipantTest, NamedProfileIsUsed) {
  const std::string file = Write("profiles.xml", kProfiles);
  Participant participant(Options(file, "footfall_test_participant"));
  EXPECT_EQ(participant.get()->get_qos().name().to_string(), "footfall-test-from-profile");
  EXPECT_EQ(participant.domain_id(), test::kDomainBase + 9);
}

TEST_F(ParticipantTest, UnknownProfileNameThrowsNamingIt) {
  const std::string file = Write("profiles.xml", kProfiles);
  const std::string message = RuntimeErrorOf([&] { Participant p(Options(file, "footfall_no_such_profile")); });
  EXPECT_NE(message.find("footfall_no_such_profile"), std::string::npos) << message;
}

TEST_F(ParticipantTest, MissingProfileFileThrowsNamingIt) {
  const std::string missing = (dir_ / "missing" / "profiles.xml").string();
  const std::string message = RuntimeErrorOf([&] { Participant p(Options(missing, "footfall_test_participant")); });
  EXPECT_NE(message.find(missing), std::string::npos) << message;
  // Also without a profile name: the file was asked for, so its absence is an error.
  const std::string message2 = RuntimeErrorOf([&] { Participant p(Options(missing, "")); });
  EXPECT_NE(message2.find(missing), std::string::npos) << message2;
}

TEST_F(ParticipantTest, UnparsableProfileFileThrowsNamingIt) {
  const std::string file = Write("broken.xml", "<profiles><participant profile_name=\"x\">");
  const std::string message = RuntimeErrorOf([&] { Participant p(Options(file, "x")); });
  EXPECT_NE(message.find(file), std::string::npos) << message;
}

TEST_F(ParticipantTest, DefaultParticipantQosUsesSharedMemoryAndTunedUdp) {
  ParticipantOptions options;
  const auto qos = DefaultParticipantQos(options);
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 2u);
  EXPECT_EQ(qos.transport().listen_socket_buffer_size, 4u << 20);
  EXPECT_EQ(qos.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod,
            eprosima::fastrtps::Duration_t(0, 500'000'000));
  options.transport = Transport::kUdpOnly;
  EXPECT_EQ(DefaultParticipantQos(options).transport().user_transports.size(), 1u);
}

// A peer killed with SIGKILL leaves its shared-memory ports. Fast DDS would give the next process
// that id and reset the ports under this participant, which still writes to the old segment
// (participant.cc): the new process must take a fresh id instead, and be heard.
class ParticipantAfterAKill : public testing_support::ProcessTest {
 protected:
  ParticipantAfterAKill() : ProcessTest("footfall_participant_after_kill_") {}
  void TearDown() override { CleanUp(); }  // the test's processes and participant are gone by now
};

TEST_F(ParticipantAfterAKill, NextProcessTakesFreshPortsAndIsHeard) {
  domain_ = test::kDomainBase + 11;
  const std::string partition = test::UniquePartition("after-kill");
  const auto port = DefaultParticipantQos({}).wire_protocol().port;
  const std::vector<std::string> echo_args{FOOTFALL_DDS_ECHO, "--echo", "--domain", Domain(), "--partition", partition};
  {
    Participant self(test::Options(domain_, partition, "self"));
    EXPECT_EQ(self.get()->get_qos().wire_protocol().participant_id, 0);
    test::EchoClient client(self);
    {
      testing_support::Process first(echo_args, dir_ / "first.log");
      ASSERT_TRUE(test::PingUntilAnswered(client)) << first.Log();
      EXPECT_EQ(first.Stop(SIGKILL), -SIGKILL);
    }
    // Id 0 is this process, id 1 the killed one: its ports stay.
    EXPECT_EQ(ParticipantIdWithFreshPorts(domain_, port), 2);
    testing_support::Process second(echo_args, dir_ / "second.log");
    EXPECT_TRUE(test::PingUntilAnswered(client)) << second.Log();
    EXPECT_EQ(second.Log().find("Zombie"), std::string::npos) << "took over the killed process's ports:\n"
                                                              << second.Log();
    EXPECT_EQ(second.Stop(SIGTERM), 0) << second.Log();
  }
}

}  // namespace
}  // namespace footfall::services
