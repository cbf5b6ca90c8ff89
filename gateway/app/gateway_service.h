#pragma once
/// @file gateway_service.h
/// @brief footfall-gateway's state machine: requests -> portfolio of jobs ->
/// live workers (least loaded first) -> results re-verified with the core's
/// independent check -> best plan (TRANSIENT_LOCAL) -> done. Single-threaded:
/// DDS callbacks only enqueue events; Run() handles them in order.

#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include "footfall/cito/problem_file.h"
#include "footfall/gateway/portfolio.h"
#include "footfall/gateway/selection.h"
#include "footfall/gateway/worker_registry.h"
#include "footfall/services/topics.h"

namespace footfall::gateway {

struct GatewayConfig {
  PortfolioConfig portfolio;                          ///< used when a request names no strategies
  std::chrono::milliseconds heartbeat_timeout{2000};  ///< a worker silent this long is dead
  std::filesystem::path state_dir;                    ///< best plans survive a restart here; empty: none
  size_t max_remembered = 200;                        ///< best plans kept in state_dir
};

/// @brief The gateway process's logic over its DDS endpoints.
class GatewayService {
 public:
  GatewayService(services::Participant& participant, GatewayConfig config);
  /// Handles events until shutdown is requested.
  void Run();

 private:
  struct RequestState {
    msg::PlanRequest request;
    cito::ProblemDefinition problem;
    std::map<std::string, msg::Job> jobs;  // by job_id
    std::deque<std::string> pending;       // not assigned yet, in portfolio order
    std::set<std::string> finished;
    BestPlanSelector selector;
    uint32_t revision = 0;
    Clock::time_point received;
    std::optional<Clock::time_point> deadline;
    bool deadline_passed = false;
    bool done = false;
  };

  void Post(std::function<void()> event);
  void OnRequest(const msg::PlanRequest& r);
  void OnResult(const msg::JobResult& r);
  void OnWorkerStatus(const msg::WorkerStatus& s);
  void OnWorkerGone(const std::string& worker);
  void Requeue(const std::vector<std::string>& jobs);
  void Dispatch();
  void CheckDeadlines();
  void PublishBest(RequestState& st, bool final_plan);
  void Finish(RequestState& st, msg::DoneReason reason, const std::string& detail);
  void Reject(const std::string& request_id, const std::string& field, const std::string& message);
  void Remember(const msg::BestPlan& best);
  void RepublishRemembered();

  services::Participant& participant_;
  GatewayConfig config_;
  WorkerRegistry workers_;
  std::map<std::string, RequestState> requests_;
  std::map<std::string, std::string> job_request_;  // job_id -> request_id
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, std::string> worker_instances_;

  std::mutex events_mutex_;
  std::condition_variable events_cv_;
  std::deque<std::function<void()>> events_;

  std::unique_ptr<services::Writer<msg::Job>> job_writer_;
  std::unique_ptr<services::Writer<msg::BestPlan>> best_writer_;
  std::unique_ptr<services::Writer<msg::ErrorReport>> error_writer_;
  std::unique_ptr<services::Writer<msg::RequestDone>> done_writer_;
  std::unique_ptr<services::Reader<msg::PlanRequest>> request_reader_;
  std::unique_ptr<services::Reader<msg::JobResult>> result_reader_;
  std::unique_ptr<services::Reader<msg::WorkerStatus>> status_reader_;
};

}  // namespace footfall::gateway
