#pragma once
/// @file gateway_service.h
/// @brief footfall-gateway's state machine: requests -> portfolio of jobs ->
/// live workers (least loaded first) -> results re-verified with the core's
/// independent check, then replayed in MuJoCo by the referee (off the state lock)
/// -> best plan (TRANSIENT_LOCAL, with the referee's verdict) -> done -> forgotten
/// after a grace period. One event at a time under one state lock: a DDS callback
/// handles its sample on its own thread (Handle); Run() sleeps until the next
/// timer (deadline, start confirmation, warm-start window, forgetting, heartbeat
/// expiry) and runs the samples that arrived while the service was constructed. The MuJoCo
/// referee runs on a thread of its own (never on a DDS receive thread: a 2 s replay there delayed
/// worker statuses until live planners looked dead).
///
/// One gateway of a domain answers (election.h): the others are hot standbys that follow the active
/// one's requests and best plans and resume them when it dies. Accepted requests are kept in the
/// state directory until they end (request_store.h), so a restarted gateway resumes them too.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <vector>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>

#include "footfall/cito/transcription/problem_file.h"
#include "footfall/gateway/election.h"
#include "footfall/gateway/portfolio.h"
#include "footfall/gateway/request_store.h"
#include "footfall/gateway/referee_verdict.h"
#include "footfall/gateway/selection.h"
#include "footfall/gateway/worker_registry.h"
#include "footfall/services/gateway_presence.h"
#include "footfall/services/topics.h"
#include "warm_start_client.h"

namespace footfall::gateway {

struct GatewayConfig {
  PortfolioConfig portfolio;                          ///< used when a request names no strategies
  std::chrono::milliseconds heartbeat_timeout{2000};  ///< a worker silent this long is dead
  std::filesystem::path state_dir;                    ///< best plans survive a restart here; empty: none
  size_t max_remembered = 200;                        ///< best plans kept in state_dir
  /// A job assigned to a worker must show up in that worker's WorkerStatus.current_job_id (or its
  /// result arrive) within this time, else it is requeued (preferably on another worker).
  std::chrono::milliseconds start_timeout{3000};
  /// A finished (or rejected) request's state, its best plan and RequestDone instances are dropped
  /// this long after it ended (late clients can fetch its best plan until then).
  std::chrono::milliseconds forget_after{60000};
  size_t max_finished_ids = 10000;  ///< ids of forgotten requests kept so that duplicates are ignored
  /// How long a request waits for footfall-warmstart's candidates before it solves cold (only when
  /// a warm-start service is listening); 0: never ask.
  std::chrono::milliseconds warmstart_window{300};
  uint32_t warmstart_candidates = 0;  ///< k asked of the service; 0: the service's default
  /// Replay every valid result in MuJoCo (footfall_referee) against the request's own problem;
  /// the best plan prefers a pass and carries the verdict. Off: every verdict is "not_run".
  bool verify = true;
  referee::RefereeOptions referee;    ///< thresholds as footfall-verify's defaults
  /// How long a starting gateway looks for an active one before it may become active itself
  /// (longer than discovery, which takes 10-80 ms and at worst one 0.5 s announcement period).
  std::chrono::milliseconds election_wait{1000};
};

/// @brief The gateway process's logic over its DDS endpoints.
class GatewayService {
 public:
  GatewayService(services::Participant& participant, GatewayConfig config);
  ~GatewayService();
  /// Runs the timers until shutdown is requested.
  void Run();

 private:
  /// The participant that wrote a sample (its writer's GUID prefix).
  using Writer = eprosima::fastrtps::rtps::GuidPrefix_t;
  struct JobState {
    msg::Job job;
    bool written = false;   // the job instance exists on the writer (written at least once)
    bool released = false;  // ... and has been unregistered again
    std::optional<Clock::time_point> confirm_by;  // assigned, not yet seen started by its worker
    std::set<std::string> unconfirmed_by;         // workers that let it time out
    std::string start;                            // "cold" or "warm <kind> from <sources>"
  };
  struct RequestState {
    msg::PlanRequest request;
    cito::ProblemDefinition problem;
    std::map<std::string, JobState> jobs;  // by job_id
    std::deque<std::string> pending;       // not assigned yet, in portfolio order
    std::set<std::string> finished;
    BestPlanSelector selector;
    uint32_t revision = 0;
    std::optional<Clock::time_point> deadline;
    bool deadline_passed = false;
    bool done = false;
    PortfolioConfig portfolio;                    // this request's portfolio
    std::optional<Clock::time_point> warm_until;  // waiting for warm-start candidates until then
    // The referee's own parse of the request's problem (never the gateway's copy that CheckPlan
    // uses under the state lock, nor anything from a result): shared with referee runs that may
    // outlive the request's state.
    std::shared_ptr<const cito::ProblemDefinition> referee_problem;
    std::set<std::string> refereeing;  // results in, their referee run not yet done
    bool deadline_waits_for_referee = false;  // the deadline passed; it ends when `refereeing` is empty
    std::set<std::string> killed_workers;     // workers that died while running one of its jobs
    // The participant that wrote the request first: the only one whose CancelRequest counts.
    std::optional<eprosima::fastrtps::rtps::GuidPrefix_t> submitter;
    int seeded = 0;  // valid best plans from before a restart or takeover offered to `selector`
    bool gait_refined = false;  // its phase-based refinement job exists (MaybeRefineGait)
  };
  /// A valid result on its way to the referee (off the state lock), then to the selector.
  struct PendingReferee {
    std::string request_id;
    Candidate candidate;
    std::shared_ptr<const cito::ProblemDefinition> problem;
    std::string interpolation_json;  // the worker's text, kept only if it names its input interpolation
  };

  /// A request this gateway knows but does not serve yet: seen while standby or electing (the
  /// active gateway answers it), or found in the state directory. Admitted on activation.
  struct Followed {
    msg::PlanRequest request;
    uint64_t received_unix_ns = 0;
    std::optional<msg::BestPlan> best;  // the active gateway's latest (or the remembered) best plan
  };

  void Post(std::function<void()> event);
  /// Runs a DDS callback's event on the calling (listener) thread under the state lock; before the
  /// service is ready, posts it to the loop instead (so `event` must own what it captures).
  void Handle(const std::function<void()>& event);
  /// Handle(on(sample)) without copying the sample; only before the service is ready, the posted
  /// event holds a copy (the sample does not outlive the callback).
  template <class Sample, class On>
  void HandleSample(const Sample& sample, On on) {
    if (stopping_) return;
    if (!ready_) return Post([on, sample] { on(sample); });
    Handle([&] { on(sample); });
  }
  static void RunEvent(const std::function<void()>& event);
  Clock::time_point NextTimer(Clock::time_point now) const;
  void OnRequest(const msg::PlanRequest& r);
  /// Checks and runs a request received at `received_unix_ns` (the deadline counts from then). `seed`:
  /// its best plan before this gateway took it over (re-verified, then it competes; a final one ends
  /// the request at once).
  void Admit(const msg::PlanRequest& r, uint64_t received_unix_ns, const msg::BestPlan* seed);
  /// Parses the request's problem (for re-verification and the referee); a problem that does not
  /// parse withdraws the request with an ErrorReport. False then.
  bool ParseProblemOf(RequestState& st);
  /// Offers a best plan published before a restart or takeover to the request's selector.
  void Seed(RequestState& st, const msg::BestPlan& b);
  /// Standby: the active gateway's best plans and RequestDones of the requests followed.
  void OnFollowedBest(const msg::BestPlan& b, const Writer& from);
  void OnFollowedDone(const msg::RequestDone& d, const Writer& from);
  bool FromActivePeer(const Writer& from) const;
  /// Recomputes this gateway's role from the others' statuses (election.h); activates it if due.
  void Elect(Clock::time_point now);
  void Activate();
  msg::GatewayStatus Status() const;
  /// The referee thread: runs queued valid results through MuJoCo, then OnRefereed.
  void RefereeLoop();
  void EnqueueReferee(PendingReferee pending);
  /// Drops a request and its jobs' instances (forgotten, or withdrawn after its jobs went out).
  void Withdraw(RequestState& st);
  /// Turns a request into its jobs: the portfolio over `warm` candidates plus cold variants.
  void Expand(RequestState& st, const std::vector<const msg::WarmStartCandidate*>& warm);
  void OnWarmStartReply(const msg::WarmStartReply& r);
  void CheckWarmStartWindows(Clock::time_point now);
  /// A job's result: counted only from the assigned worker's participant (`writer`) for the
  /// assigned attempt; checked here (CheckPlan, CheckPlanMeetsTask against the request's own
  /// problem); a valid one that the referee must judge is returned for RunRefereeOf (without the
  /// state lock) and then OnRefereed.
  std::optional<PendingReferee> OnResult(const msg::JobResult& r, const Writer& writer);
  /// Runs the referee on a pending result; serialized by referee_mutex_ (MuJoCo and the referee
  /// problem are used by one thread at a time).
  void RunRefereeOf(PendingReferee& pending);
  void OnRefereed(PendingReferee pending);
  /// Offers a judged candidate and ends the request when it was its last result.
  void Conclude(RequestState& st, Candidate c);
  /// The first valid discovered gait of a request without one seeds a phase-based refinement
  /// (59.9): one more job with contact.phases from the plan's contact timeline, warm-started from
  /// the plan (PortfolioConfig::weigh_gaits).
  void MaybeRefineGait(RequestState& st, const Candidate& c);
  /// A client's CancelRequest: ends the open request (DONE_CANCELLED; its workers cancel its jobs)
  /// if it comes from the participant that submitted it, with its client_id.
  void OnCancel(const msg::CancelRequest& c, const Writer& from);
  void OnWorkerStatus(const msg::WorkerStatus& s);
  void OnWorkerGone(const std::string& worker);
  /// Puts jobs back in their requests' queues. `worker_died`: their worker died running them; a
  /// request whose jobs were out on kQuarantineAfterKills workers that died is quarantined.
  void Requeue(const std::vector<std::string>& jobs, const char* why, bool worker_died = false);
  /// Ends a request that killed planners (DONE_FAILED) and refuses its problem text from now on.
  void Quarantine(RequestState& st);
  void Dispatch();
  void CheckDeadlines();
  void CheckStartConfirmations(Clock::time_point now);
  void ReleaseJob(JobState& js);
  void Forget(Clock::time_point now);
  void RememberFinishedId(const std::string& request_id);
  msg::BestPlan PublishBest(RequestState& st, bool final_plan);
  /// Ends a request: its final best plan (if any), then the RequestDone; releases its jobs.
  void Finish(RequestState& st, msg::DoneReason reason, const std::string& detail);
  static msg::RequestDone DoneSample(const std::string& request_id, msg::DoneReason reason, const std::string& detail);
  void Reject(const std::string& request_id, const std::string& field, const std::string& message);
  void Remember(const msg::BestPlan& best);
  /// Reads state_dir's best plans into remembered_ (a file that does not read is named and skipped).
  void LoadRemembered();
  /// Publishes remembered_ (late consumers get them for one grace period), on activation.
  void RepublishRemembered();

  services::Participant& participant_;
  GatewayConfig config_;
  WorkerRegistry workers_;
  std::map<std::string, RequestState> requests_;
  // The requests not done yet: timers and dispatch look only at these, not at the finished ones
  // kept for --forget-after (their number grows with the request rate).
  std::map<std::string, RequestState*> open_;
  std::map<std::string, std::string> job_request_;  // job_id -> request_id
  std::map<eprosima::fastrtps::rtps::InstanceHandle_t, std::string> worker_instances_;
  std::map<std::string, Writer> worker_writers_;  // worker id -> the participant of its WorkerStatus writer
  struct ToForget {
    Clock::time_point at;
    std::string request_id;
    bool rejected;  // no RequestState: only its ErrorReport and RequestDone instances
    bool best_plan; // (rejected or republished) a BestPlan instance exists
  };
  std::deque<ToForget> forget_queue_;            // in `at` order (one grace period for all)
  std::set<std::string> rejected_;               // rejected, not forgotten yet: duplicates are re-answered
  std::set<std::string> finished_ids_;           // forgotten: duplicates are ignored
  std::deque<std::string> finished_order_;       // the same, oldest first (bounded)
  // Problem texts (Fnv1a64Hex of problem_yaml) of quarantined requests -> why: a request with the
  // same text is rejected at once (bounded, oldest forgotten first).
  std::map<std::string, std::string> quarantined_;
  std::deque<std::string> quarantined_order_;

  // The gateway's state (everything above) is guarded by state_mutex_: DDS callbacks handle their
  // samples on their own thread (Handle), the loop runs the timers (Run).
  std::mutex state_mutex_;
  std::mutex referee_mutex_;        ///< one referee run at a time (taken without state_mutex_)
  Clock::time_point wake_at_;       ///< when the loop wakes next (state_mutex_)
  std::atomic<bool> ready_{false};  ///< constructed: callbacks may handle samples themselves
  std::atomic<bool> stopping_{false};  ///< destructing: callbacks drop their samples

  std::mutex events_mutex_;
  std::condition_variable events_cv_;
  std::vector<std::function<void()>> events_;  ///< posted before ready_, run by the loop
  bool wake_ = false;                          ///< (events_mutex_) recompute the next timer

  std::unique_ptr<services::Writer<msg::Job>> job_writer_;
  std::unique_ptr<services::Writer<msg::BestPlan>> best_writer_;
  std::unique_ptr<services::Writer<msg::ErrorReport>> error_writer_;
  std::unique_ptr<services::Writer<msg::RequestDone>> done_writer_;
  std::unique_ptr<services::Reader<msg::PlanRequest>> request_reader_;
  std::unique_ptr<services::Reader<msg::CancelRequest>> cancel_reader_;
  std::unique_ptr<services::Reader<msg::JobResult>> result_reader_;
  std::unique_ptr<services::Reader<msg::WorkerStatus>> status_reader_;
  std::unique_ptr<WarmStartClient> warm_;

  // One gateway answers (election.h). Guarded by state_mutex_.
  std::string gateway_id_;
  uint64_t started_unix_ns_ = 0;
  Role role_ = Role::kElecting;
  uint64_t role_since_unix_ns_ = 0;
  Clock::time_point active_since_{};  // when this gateway became active (jobs are adopted only soon after)
  Clock::time_point elect_after_;      // the election wait ends
  std::string last_active_;            // the last active gateway seen alive (whom a takeover succeeds)
  std::string succeeds_;               // set on a takeover
  std::map<std::string, Followed> followed_;      // by request id, until activation
  std::map<std::string, msg::BestPlan> remembered_;  // best plans from state_dir, republished on activation
  // The active gateway's latest best plan of each request it has not finished, whether this one saw
  // the request or not (a client resends it after a takeover): the seed when it is admitted. Kept
  // for one grace period after the activation.
  std::map<std::string, msg::BestPlan> followed_best_;
  std::optional<Clock::time_point> drop_followed_best_at_;
  std::optional<RequestStore> store_;  // accepted requests on disk (with state_dir)
  std::atomic<bool> drop_followers_{false};  // activated: the loop drops the follower readers
  std::unique_ptr<services::GatewayPresence> presence_;
  std::unique_ptr<services::Reader<msg::BestPlan>> follow_best_;
  std::unique_ptr<services::Reader<msg::RequestDone>> follow_done_;

  // The referee's queue and thread (RefereeLoop).
  std::mutex referee_queue_mutex_;
  std::condition_variable referee_cv_;
  std::deque<PendingReferee> referee_queue_;
  bool referee_stop_ = false;
  std::thread referee_thread_;
};

}  // namespace footfall::gateway
