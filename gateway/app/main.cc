// footfall-gateway: accepts plan requests, runs each as a portfolio of
// variants on the live planner workers, re-verifies every result, and
// publishes the best plan (TRANSIENT_LOCAL) for online consumers.
#include <CLI/CLI.hpp>

#include "footfall/services/options.h"
#include "gateway_service.h"

int main(int argc, char** argv) {
  using namespace footfall;
  CLI::App app{"footfall-gateway: picks the best plan of a portfolio of CITO solves"};
  services::CommonOptions common;
  services::AddCommonOptions(app, common);
  gateway::GatewayConfig config;
  std::vector<std::string> strategies = config.portfolio.strategies;
  double heartbeat_timeout_s = 2.0;
  std::string state_dir;
  app.add_option("--strategies", strategies, "default portfolio strategies (relax fb alm)");
  app.add_option("--seeds", config.portfolio.seeds, "default cold starts per strategy")->check(CLI::Range(1, 64));
  app.add_option("--heartbeat-timeout", heartbeat_timeout_s, "seconds of silence before a worker counts as dead")
      ->check(CLI::Range(0.1, 60.0));
  app.add_option("--state-dir", state_dir, "keep accepted requests and best plans here: a restarted gateway resumes and republishes them");
  double start_timeout_s = 3.0, forget_after_s = 60.0;
  app.add_option("--start-timeout", start_timeout_s,
                 "seconds a worker has to show an assigned job as started before it is requeued")
      ->check(CLI::Range(0.1, 600.0));
  app.add_option("--forget-after", forget_after_s,
                 "seconds after a request ended until its state and best plan are dropped")
      ->check(CLI::Range(0.0, 86400.0));
  double warmstart_window_s = 0.3;
  app.add_option("--warmstart-window", warmstart_window_s,
                 "seconds a request waits for warm-start candidates (when a footfall-warmstart listens); 0: never ask")
      ->check(CLI::Range(0.0, 60.0));
  app.add_option("--warmstart-candidates", config.warmstart_candidates, "neighbours asked of footfall-warmstart (0: its default)")
      ->check(CLI::Range(0, 16));
  app.add_option("--max-warm", config.portfolio.max_warm_candidates, "warm-start candidates solved per request")
      ->check(CLI::Range(0, 17));
  double election_wait_s = 1.0;
  app.add_option("--election-wait", election_wait_s,
                 "seconds a starting gateway looks for an active one before it answers (else it is a hot standby)")
      ->check(CLI::Range(0.1, 60.0))->capture_default_str();
  std::string weigh_gaits = config.portfolio.weigh_gaits ? "on" : "off";
  app.add_option("--weigh-gaits", weigh_gaits,
                 "weigh given against discovered gaits (59.9): a request with contact.phases also runs one "
                 "contact-implicit variant, one without them a phase-based refinement of its first valid discovered gait "
                 "(each one more job)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  std::string verify = "on";
  app.add_option("--verify", verify,
                 "replay every valid result in MuJoCo (footfall_referee, docs/referee.md); the best plan prefers a "
                 "pass and carries the verdict")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  referee::RefereeOptions& ro = config.referee;
  app.add_option("--referee-controller", ro.controller,
                 "feedback while tracking: pd | lqr | pd+lqr | auto (footfall-verify's: PD, and where it fails the "
                 "LQRs; one verdict everywhere, docs/referee.md). pd is faster (1-3 s less per failing hopper plan)")
      ->transform(CLI::CheckedTransformer(referee::TrackingControllerNames(), CLI::ignore_case))
      ->capture_default_str();
  app.add_option("--referee-max-defect", ro.max_position_defect, "m, bound on the one-step position defect")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--referee-max-base-error", ro.max_base_error, "m, bound on the tracking base error")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--referee-position-tolerance", ro.position_tolerance, "m, goal tolerance of lengths")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--referee-angle-tolerance", ro.angle_tolerance, "rad, goal tolerance of angles")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--referee-velocity-tolerance", ro.velocity_tolerance, "m/s, rad/s, goal tolerance of velocities")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--referee-foothold-tolerance", ro.foothold_tolerance, "m, slack on final.contact_x")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--referee-max-timestep", ro.max_timestep, "s, largest MuJoCo step, in (0, 0.001]")
      ->check(CLI::Range(1e-7, 1e-3))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  config.verify = verify == "on";
  config.portfolio.weigh_gaits = weigh_gaits == "on";
  config.warmstart_window = std::chrono::milliseconds(static_cast<int>(warmstart_window_s * 1000));
  if (!services::StartProcess("footfall-gateway", common)) return 2;
  config.portfolio.strategies = strategies;
  config.heartbeat_timeout = std::chrono::milliseconds(static_cast<int>(heartbeat_timeout_s * 1000));
  config.state_dir = state_dir;
  config.start_timeout = std::chrono::milliseconds(static_cast<int>(start_timeout_s * 1000));
  config.forget_after = std::chrono::milliseconds(static_cast<long long>(forget_after_s * 1000));
  config.election_wait = std::chrono::milliseconds(static_cast<int>(election_wait_s * 1000));
  try {
    services::Participant participant(common.ToParticipantOptions("footfall-gateway", services::Role::kGateway));
    gateway::GatewayService service(participant, config);
    service.Run();
  } catch (const std::exception& e) {
    spdlog::critical("footfall-gateway: {}", e.what());
    return 1;
  }
  return 0;
}
