// footfall_dds_echo: the peer process of the DDS tests.
//   --echo            write every JobResult received on footfall/test/echo_request back, unchanged,
//                     on footfall/test/echo_reply (JobResult QoS on both)
//   --inline          echo on Fast DDS's listener thread (as the gateway handles samples), not on the
//                     reader's dispatch thread (bench/pipeline_bench.cc's hop calibration)
//   --worker-id ID    publish a WorkerStatus for ID every 200 ms on footfall/worker_status
// Runs until SIGTERM / SIGINT. Exit codes: 0 clean shutdown, 2 bad arguments or DDS setup failed.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include "dds_test_util.h"
#include "footfall/services/options.h"
#include "footfall/services/participant.h"
#include "footfall/services/signals.h"
#include "footfall/services/topics.h"

using namespace footfall;
using namespace footfall::services;
using namespace std::chrono_literals;
using EchoWriter = TypedWriter<msg::JobResult, msg::JobResultPubSubType>;
using EchoReader = TypedReader<msg::JobResult, msg::JobResultPubSubType>;

int main(int argc, char** argv) {
  CLI::App app{"footfall_dds_echo: peer process of Footfall's DDS tests"};
  CommonOptions common;
  common.log_level = "warn";
  common.heap_reserve_mib = 0;  // started by many tests: no start-up delay unless asked (the pipeline bench)
  std::string partition, worker_id, transport = "both";
  bool echo = false, inline_echo = false;
  AddCommonOptions(app, common);
  app.add_option("--partition", partition, "DDS partition of all endpoints");
  app.add_option("--transport", transport, "both | shm | udp")->check(CLI::IsMember({"both", "shm", "udp"}));
  app.add_flag("--echo", echo, "echo JobResult samples from echo_request to echo_reply");
  app.add_flag("--inline", inline_echo, "echo on Fast DDS's listener thread");
  app.add_option("--worker-id", worker_id, "publish WorkerStatus heartbeats as this worker");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    if (!StartProcess("footfall_dds_echo", common)) return 2;

    ParticipantOptions participant_options = common.ToParticipantOptions("footfall_dds_echo", Role::kClient);
    participant_options.partition = partition;
    participant_options.transport = transport == "shm"   ? Transport::kSharedMemoryOnly
                                    : transport == "udp" ? Transport::kUdpOnly
                                                         : Transport::kSharedMemoryAndUdp;
    Participant participant(participant_options);

    std::unique_ptr<EchoWriter> replies;
    std::unique_ptr<EchoReader> requests;
    if (echo) {
      replies = std::make_unique<EchoWriter>(participant, test::kEchoReplyTopic, JobResultQos().writer);
      requests = std::make_unique<EchoReader>(
          participant, test::kEchoRequestTopic, JobResultQos().reader,
          EchoReader::Callbacks{.on_sample = [&](const msg::JobResult& result, const eprosima::fastdds::dds::SampleInfo&) {
            // The request may arrive before our reply writer matched the test's reader (VOLATILE).
            if (!replies->WaitForMatch(5s)) spdlog::warn("echo: no reply reader matched; replying anyway");
            if (!replies->WriteFinal(result)) spdlog::error("echo: reply to '{}' failed", result.job_id());
          },
                                .on_listener_thread = inline_echo});
    }

    std::unique_ptr<Writer<msg::WorkerStatus>> status_writer;
    msg::WorkerStatus status;
    if (!worker_id.empty()) {
      status_writer = MakeWriter<msg::WorkerStatus>(participant);
      status.worker_id(worker_id);
      status.schema_version(msg::CURRENT_SCHEMA_VERSION);
      status.state(msg::WORKER_IDLE);
      status.capacity(1);
      status.backends({msg::BACKEND_IPOPT});
      status.pid(static_cast<uint32_t>(::getpid()));
      char host[256] = {};
      ::gethostname(host, sizeof host - 1);
      status.host(host);
    }

    do {
      if (status_writer) {
        status.heartbeat_seq(status.heartbeat_seq() + 1);
        if (!status_writer->Write(status)) spdlog::warn("worker status write failed");
      }
    } while (!WaitForShutdown(200ms));
    return 0;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
}
