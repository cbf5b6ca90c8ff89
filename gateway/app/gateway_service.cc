#include "gateway_service.h"

#include "request_check.h"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_problem.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/cito/transcription/problem_file.h"
#include "footfall/cito/text.h"
#include "footfall/services/conversions.h"
#include "footfall/services/ids.h"
#include "footfall/services/logging.h"
#include "footfall/services/signals.h"

namespace footfall::gateway {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;

namespace {

/// How long after activation a job that a worker shows running for an earlier gateway is adopted
/// (OnWorkerStatus): several heartbeat periods of the planners (0.5 s by default).
constexpr std::chrono::seconds kAdoptionWindow{3};

/// A request whose jobs were running on this many planners that died is quarantined.
constexpr size_t kQuarantineAfterKills = 2;

msg::RefereeVerdict ToMsgVerdict(RefereeVerdict::Kind kind) {
  switch (kind) {
    case RefereeVerdict::Kind::kPass: return msg::REFEREE_PASS;
    case RefereeVerdict::Kind::kFail: return msg::REFEREE_FAIL;
    case RefereeVerdict::Kind::kNotRun: return msg::REFEREE_NOT_RUN;
  }
  return msg::REFEREE_NOT_RUN;
}

msg::RefereeNumbers ToRefereeNumbers(const RefereeVerdict& v) {
  msg::RefereeNumbers n;
  n.verdict(ToMsgVerdict(v.kind));
  n.max_defect_m(v.max_defect_m);
  n.max_base_error_m(v.max_base_error_m);
  n.task_success(v.task_success);
  n.reason(Bounded(v.reason));
  n.time_s(v.time_s);
  return n;
}

RefereeVerdict FromRefereeNumbers(const msg::RefereeNumbers& n) {
  RefereeVerdict v;
  v.kind = n.verdict() == msg::REFEREE_PASS   ? RefereeVerdict::Kind::kPass
           : n.verdict() == msg::REFEREE_FAIL ? RefereeVerdict::Kind::kFail
                                              : RefereeVerdict::Kind::kNotRun;
  v.max_defect_m = n.max_defect_m();
  v.max_base_error_m = n.max_base_error_m();
  v.task_success = n.task_success();
  v.reason = n.reason().to_string();
  v.time_s = n.time_s();
  return v;
}

/// The verdict as one JSON line, for the state directory.
std::string VerdictJson(const RefereeVerdict& v) {
  return nlohmann::json{{"verdict", ToString(v.kind)},       {"max_defect_m", v.max_defect_m},
                        {"max_base_error_m", v.max_base_error_m}, {"task_success", v.task_success},
                        {"reason", v.reason},                 {"time_s", v.time_s}}
      .dump();
}

RefereeVerdict VerdictFromJson(const std::string& line) {
  const nlohmann::json j = nlohmann::json::parse(line);  // throws on a corrupt line
  RefereeVerdict v;
  v.kind = VerdictKindFromString(j.at("verdict").get<std::string>());
  v.max_defect_m = j.at("max_defect_m").get<double>();
  v.max_base_error_m = j.at("max_base_error_m").get<double>();
  v.task_success = j.at("task_success").get<bool>();
  v.reason = Bounded(j.at("reason").get<std::string>());
  v.time_s = j.at("time_s").get<double>();
  return v;
}

StoredRequest ToStored(const msg::PlanRequest& r, uint64_t received_unix_ns) {
  StoredRequest s;
  s.request_id = r.request_id();
  s.client_id = r.client_id();
  s.problem_name = r.problem_name();
  s.problem_yaml = r.problem_yaml();
  s.warm_start_json = r.warm_start_json();
  s.deadline_s = r.deadline_s();
  s.improve_after_deadline = r.improve_after_deadline();
  s.strategies.assign(r.strategies().begin(), r.strategies().end());
  s.backends.assign(r.backends().begin(), r.backends().end());
  s.seeds_per_variant = r.seeds_per_variant();
  s.submitted_unix_ns = r.submitted_unix_ns();
  s.received_unix_ns = received_unix_ns;
  return s;
}

msg::PlanRequest FromStored(const StoredRequest& s) {
  msg::PlanRequest r;
  r.request_id(s.request_id);
  r.schema_version(msg::CURRENT_SCHEMA_VERSION);
  r.client_id(s.client_id);
  r.problem_name(s.problem_name);
  r.problem_yaml(s.problem_yaml);
  r.warm_start_json(s.warm_start_json);
  r.deadline_s(s.deadline_s);
  r.improve_after_deadline(s.improve_after_deadline);
  r.strategies(s.strategies);
  r.backends(s.backends);
  r.seeds_per_variant(s.seeds_per_variant);
  r.submitted_unix_ns(s.submitted_unix_ns);
  return r;
}

}  // namespace

GatewayService::GatewayService(services::Participant& participant, GatewayConfig config)
    : participant_(participant), config_(std::move(config)), workers_(config_.heartbeat_timeout) {
  job_writer_ = services::MakeWriter<msg::Job>(participant_);
  best_writer_ = services::MakeWriter<msg::BestPlan>(participant_);
  error_writer_ = services::MakeWriter<msg::ErrorReport>(participant_);
  done_writer_ = services::MakeWriter<msg::RequestDone>(participant_);
  request_reader_ = services::MakeReader<msg::PlanRequest>(
      participant_, {.on_sample = [this](const msg::PlanRequest& r, const dds::SampleInfo& info) {
        services::TracePoint("gw_request_rx", r.request_id());
        HandleSample(r, [this, writer = info.sample_identity.writer_guid().guidPrefix](const msg::PlanRequest& s) {
          OnRequest(s);
          if (auto it = requests_.find(s.request_id()); it != requests_.end() && !it->second.submitter)
            it->second.submitter = writer;
        });
      },
                     // Handled on Fast DDS's listener thread, under the state lock (no hand-off to the loop).
                     .on_listener_thread = true});
  cancel_reader_ = services::MakeReader<msg::CancelRequest>(
      participant_, {.on_sample =
                         [this](const msg::CancelRequest& c, const dds::SampleInfo& info) {
                           HandleSample(c, [this, writer = info.sample_identity.writer_guid().guidPrefix](
                                               const msg::CancelRequest& s) { OnCancel(s, writer); });
                         },
                     .on_listener_thread = true});
  result_reader_ = services::MakeReader<msg::JobResult>(
      participant_, {.on_sample = [this](const msg::JobResult& r, const dds::SampleInfo& info) {
        services::TracePoint("gw_result_rx", r.job_id());
        const Writer writer = info.sample_identity.writer_guid().guidPrefix;  // which participant wrote it
        if (!ready_) {  // still constructing: the loop handles it
          return Post([this, r, writer] {
            if (auto pending = OnResult(r, writer)) EnqueueReferee(std::move(*pending));
          });
        }
        std::optional<PendingReferee> pending;
        Handle([&] { pending = OnResult(r, writer); });  // no copy of a 300 kB plan
        // The MuJoCo replay takes up to ~2 s (docs/referee.md): on the referee thread, so that this
        // receive thread goes on delivering worker statuses and results meanwhile.
        if (pending) EnqueueReferee(std::move(*pending));
      },
                     .on_listener_thread = true});
  status_reader_ = services::MakeReader<msg::WorkerStatus>(
      participant_,
      {.on_sample =
           [this](const msg::WorkerStatus& s, const dds::SampleInfo& info) {
             if (auto bad = services::CheckIds(s)) {  // never a worker: no job is assigned to it
               spdlog::warn("worker status refused: {}: {}", bad->field, bad->message);
               return;
             }
             HandleSample(s, [this, handle = info.instance_handle,
                              writer = info.sample_identity.writer_guid().guidPrefix](const msg::WorkerStatus& st) {
               // A live worker's id belongs to the participant that announced it first: a status
               // of that id from another participant is a forgery (its results would count).
               auto known = worker_writers_.find(st.worker_id());
               if (known != worker_writers_.end() && !(known->second == writer) && workers_.alive(st.worker_id())) {
                 spdlog::warn("worker status refused: worker_id {} is already a live worker of another participant",
                              st.worker_id());
                 return;
               }
               worker_writers_[st.worker_id()] = writer;
               worker_instances_[handle] = st.worker_id();
               OnWorkerStatus(st);
             });
           },
       // The worker's writer is gone (process killed, liveliness lost): its jobs go back to the queue.
       .on_instance_state =
           [this](const dds::SampleInfo& info) {
             if (info.instance_state == dds::ALIVE_INSTANCE_STATE) return;
             const bool disposed = info.instance_state == dds::NOT_ALIVE_DISPOSED_INSTANCE_STATE;
             const Writer from = eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle).guidPrefix;
             Handle([this, handle = info.instance_handle, disposed, from] {
               auto it = worker_instances_.find(handle);
               if (it == worker_instances_.end()) return;
               // Any writer of the instance can dispose it: only the worker's own participant may
               // say it is gone that way (heartbeats and liveliness still tell a real death).
               if (auto w = worker_writers_.find(it->second); disposed && w != worker_writers_.end() && !(w->second == from)) {
                 spdlog::warn("worker {}: disposed by another participant; ignored", it->second);
                 return;
               }
               OnWorkerGone(it->second);
             });
           },
       .on_listener_thread = true});
  if (config_.warmstart_window.count() > 0)
    warm_ = std::make_unique<WarmStartClient>(
        participant_, [this](const msg::WarmStartReply& r) {
          HandleSample(r, [this](const msg::WarmStartReply& s) { OnWarmStartReply(s); });  // k + 1 plans: no copy
        });
  // Standby: the active gateway's answers, so that a takeover resumes each open request from its
  // best plan and skips the finished ones. Dropped on activation.
  follow_best_ = services::MakeReader<msg::BestPlan>(
      participant_, {.on_sample = [this](const msg::BestPlan& b, const dds::SampleInfo& info) {
        if (drop_followers_) return;
        HandleSample(b, [this, from = info.sample_identity.writer_guid().guidPrefix](const msg::BestPlan& s) {
          OnFollowedBest(s, from);
        });
      },
                     .on_listener_thread = true});
  follow_done_ = services::MakeReader<msg::RequestDone>(
      participant_, {.on_sample = [this](const msg::RequestDone& d, const dds::SampleInfo& info) {
        if (drop_followers_) return;
        HandleSample(d, [this, from = info.sample_identity.writer_guid().guidPrefix](const msg::RequestDone& s) {
          OnFollowedDone(s, from);
        });
      },
                     .on_listener_thread = true});
  {
    char host[256] = {0};
    gethostname(host, sizeof(host) - 1);
    gateway_id_ = services::DerivedId(host, "-" + std::to_string(getpid()));
  }
  started_unix_ns_ = role_since_unix_ns_ = services::UnixNanoseconds();
  elect_after_ = Clock::now() + config_.election_wait;
  if (!config_.state_dir.empty()) {
    LoadRemembered();
    store_.emplace(config_.state_dir);
    RequestStore::Loaded stored = store_->LoadAll();
    for (const std::string& e : stored.errors) spdlog::warn("ignoring stored request {}", e);
    for (const StoredRequest& sr : stored.requests) {
      Followed& f = followed_[sr.request_id];
      f.request = FromStored(sr);
      f.received_unix_ns = sr.received_unix_ns;
      if (auto b = remembered_.find(sr.request_id); b != remembered_.end()) f.best = b->second;
    }
    if (!stored.requests.empty())
      spdlog::info("{} unfinished request(s) in {}: resumed once this gateway is active", stored.requests.size(),
                   config_.state_dir.string());
  }
  presence_ = std::make_unique<services::GatewayPresence>(participant_, true, [this] {
    Handle([this] { Elect(Clock::now()); });
  });
  presence_->Announce(Status());
  referee_thread_ = std::thread([this] { RefereeLoop(); });
  ready_ = true;  // from now on DDS callbacks handle their samples themselves (Handle)
}

GatewayService::~GatewayService() {
  // The readers go first, while everything their callbacks touch is alive: each reset waits for
  // its running callback, and Handle drops what arrives meanwhile. Left to the members'
  // destruction order, a status callback ran while the store, the presence and the referee
  // queue's mutex were already gone, and a stopping gateway hung until SIGKILL (CI,
  // Launch.LocalDeploymentSurvivesKilledPlannerAndGateway). Not under the state lock: a
  // callback may be waiting for it.
  stopping_.store(true);
  follow_done_.reset();
  follow_best_.reset();
  presence_.reset();
  warm_.reset();
  status_reader_.reset();
  result_reader_.reset();
  cancel_reader_.reset();
  request_reader_.reset();
  {
    std::lock_guard<std::mutex> lock(referee_queue_mutex_);
    referee_stop_ = true;
  }
  referee_cv_.notify_all();
  if (referee_thread_.joinable()) referee_thread_.join();
}

void GatewayService::EnqueueReferee(PendingReferee pending) {
  {
    std::lock_guard<std::mutex> lock(referee_queue_mutex_);
    referee_queue_.push_back(std::move(pending));
  }
  referee_cv_.notify_one();
}

void GatewayService::RefereeLoop() {
  for (;;) {
    PendingReferee pending;
    {
      std::unique_lock<std::mutex> lock(referee_queue_mutex_);
      referee_cv_.wait(lock, [&] { return referee_stop_ || !referee_queue_.empty(); });
      if (referee_stop_) return;
      pending = std::move(referee_queue_.front());
      referee_queue_.pop_front();
    }
    RunRefereeOf(pending);
    Handle([&] { OnRefereed(std::move(pending)); });
  }
}

msg::GatewayStatus GatewayService::Status() const {
  msg::GatewayStatus s;
  s.gateway_id(gateway_id_);
  s.schema_version(msg::CURRENT_SCHEMA_VERSION);
  s.role(role_ == Role::kActive ? msg::GATEWAY_ACTIVE : role_ == Role::kStandby ? msg::GATEWAY_STANDBY : msg::GATEWAY_ELECTING);
  s.started_unix_ns(started_unix_ns_);
  s.succeeds(succeeds_);
  s.role_since_unix_ns(role_since_unix_ns_);
  return s;
}

bool GatewayService::FromActivePeer(const Writer& from) const {
  const auto peer = presence_->Peer(from);
  return peer && peer->role == msg::GATEWAY_ACTIVE;
}

void GatewayService::Elect(Clock::time_point now) {
  if (role_ == Role::kActive) return;
  std::vector<ElectionPeer> others;
  for (const auto& [prefix, p] : presence_->Peers()) {
    const Role role = p.role == msg::GATEWAY_ACTIVE ? Role::kActive
                      : p.role == msg::GATEWAY_STANDBY ? Role::kStandby
                                                       : Role::kElecting;
    if (role == Role::kActive && p.alive) last_active_ = p.gateway_id;
    others.push_back({p.gateway_id, role, p.started_unix_ns, p.alive});
  }
  const Role next = gateway::Elect(role_, {gateway_id_, Role::kElecting, started_unix_ns_, true}, others,
                                   now >= elect_after_);
  if (next == role_) return;
  if (next == Role::kActive) return Activate();
  role_ = next;
  role_since_unix_ns_ = services::UnixNanoseconds();
  presence_->Announce(Status());
  if (role_ == Role::kStandby)
    spdlog::info("gateway standby on domain {} ({} answers; this one takes over when it dies)", participant_.domain_id(),
                 last_active_.empty() ? "an earlier gateway" : last_active_);
}

void GatewayService::Activate() {
  const bool takeover = role_ == Role::kStandby && !last_active_.empty();
  if (takeover) succeeds_ = last_active_;
  role_ = Role::kActive;
  role_since_unix_ns_ = services::UnixNanoseconds();
  active_since_ = Clock::now();
  presence_->Announce(Status());
  drop_followers_ = true;
  if (takeover) spdlog::warn("gateway {} took over from {} (not heard for {} ms)", gateway_id_, succeeds_,
                             services::kGatewayStatusLease.count());
  spdlog::info("gateway ready on domain {} (active, {})", participant_.domain_id(), gateway_id_);
  RepublishRemembered();
  std::vector<Followed*> order;
  for (auto& [id, f] : followed_) order.push_back(&f);
  std::sort(order.begin(), order.end(), [](const Followed* a, const Followed* b) { return a->received_unix_ns < b->received_unix_ns; });
  if (!order.empty()) spdlog::info("resuming {} request(s)", order.size());
  for (Followed* f : order) Admit(f->request, f->received_unix_ns, f->best ? &*f->best : nullptr);
  followed_.clear();
  if (!followed_best_.empty()) drop_followed_best_at_ = Clock::now() + config_.forget_after;
}

void GatewayService::OnFollowedBest(const msg::BestPlan& b, const Writer& from) {
  if (role_ == Role::kActive || services::CheckIds(b) || !FromActivePeer(from)) return;
  auto [it, added] = followed_best_.try_emplace(b.request_id(), b);
  if (!added && b.revision() >= it->second.revision()) it->second = b;
}

void GatewayService::OnFollowedDone(const msg::RequestDone& d, const Writer& from) {
  if (role_ == Role::kActive || services::CheckIds(d) || !FromActivePeer(from)) return;
  followed_.erase(d.request_id());
  followed_best_.erase(d.request_id());
  RememberFinishedId(d.request_id());  // a late resend of it is a duplicate, after a takeover too
}

void GatewayService::RunEvent(const std::function<void()>& event) {
  try {
    event();
  } catch (const std::exception& ex) {
    // A bad sample must never take the gateway down.
    spdlog::error("gateway: event failed: {}", ex.what());
  }
}

void GatewayService::Handle(const std::function<void()>& event) {
  if (stopping_) return;
  if (!ready_) {
    // Still constructing (callbacks may fire before the last member exists): the loop runs it.
    Post(event);
    return;
  }
  std::lock_guard<std::mutex> state(state_mutex_);
  if (stopping_) return;
  std::vector<std::function<void()>> earlier;  // posted before the service was ready: keep the order
  {
    std::lock_guard<std::mutex> lock(events_mutex_);
    earlier.swap(events_);
  }
  for (auto& e : earlier) RunEvent(e);
  RunEvent(event);
  Dispatch();  // a result frees a worker slot: offer it now, as the loop does after its events
  // The loop sleeps until its next timer; wake it only if this event brought an earlier one.
  if (NextTimer(Clock::now()) < wake_at_) {
    {
      std::lock_guard<std::mutex> lock(events_mutex_);
      wake_ = true;
    }
    events_cv_.notify_one();
  }
}

void GatewayService::Post(std::function<void()> event) {
  {
    std::lock_guard<std::mutex> lock(events_mutex_);
    events_.push_back(std::move(event));
  }
  events_cv_.notify_one();
}

Clock::time_point GatewayService::NextTimer(Clock::time_point now) const {
  // Silent workers are looked for at least every 100 ms (the heartbeat timeout is seconds).
  Clock::time_point next = now + 100ms;
  for (const auto& [id, open] : open_) {
    const RequestState& st = *open;
    if (st.warm_until) next = std::min(next, *st.warm_until);
    if (!st.deadline_passed && st.deadline) next = std::min(next, *st.deadline);
    for (const auto& [job_id, js] : st.jobs)
      if (js.confirm_by) next = std::min(next, *js.confirm_by);
  }
  if (!forget_queue_.empty()) next = std::min(next, forget_queue_.front().at);
  if (role_ == Role::kElecting) next = std::min(next, elect_after_);
  return next;
}

void GatewayService::Run() {
  spdlog::info("gateway {} on domain {}: looking for an active gateway for {} ms", gateway_id_,
               participant_.domain_id(), config_.election_wait.count());
  Clock::time_point next;
  {
    std::lock_guard<std::mutex> state(state_mutex_);
    next = wake_at_ = NextTimer(Clock::now());
  }
  while (!services::ShutdownRequested()) {
    std::vector<std::function<void()>> batch;
    {
      std::unique_lock<std::mutex> lock(events_mutex_);
      // DDS callbacks handle their samples themselves (Handle); the loop runs the timers, and
      // events posted before the service was ready.
      events_cv_.wait_until(lock, next, [&] { return !events_.empty() || wake_; });
      batch.swap(events_);
      wake_ = false;
    }
    {
      std::lock_guard<std::mutex> state(state_mutex_);
      for (auto& e : batch) RunEvent(e);
      const auto now = Clock::now();
      Requeue(workers_.ExpireSilent(now), "its worker is gone", true);
      CheckStartConfirmations(now);
      CheckWarmStartWindows(now);
      CheckDeadlines();
      Dispatch();
      Forget(now);
      Elect(now);
      next = wake_at_ = NextTimer(Clock::now());
    }
    // Not under the state lock: a reader's destructor waits for its running callback, which may be
    // waiting for that lock.
    if (drop_followers_ && follow_best_) {
      follow_best_.reset();
      follow_done_.reset();
    }
  }
  {
    std::lock_guard<std::mutex> state(state_mutex_);
    msg::GatewayStatus last = Status();
    last.role(msg::GATEWAY_STOPPED);
    presence_->Stop(last);  // a standby takes over now, not after the lease
  }
  (void)best_writer_->WaitForAcknowledgments(1s);
}

msg::RequestDone GatewayService::DoneSample(const std::string& request_id, msg::DoneReason reason,
                                            const std::string& detail) {
  msg::RequestDone d;
  d.request_id(request_id);
  d.schema_version(msg::CURRENT_SCHEMA_VERSION);
  d.reason(reason);
  d.detail(detail);
  d.done_unix_ns(services::UnixNanoseconds());
  return d;
}

void GatewayService::Reject(const std::string& request_id, const std::string& field, const std::string& message) {
  spdlog::warn("request '{}' rejected: {}: {}", request_id, field, message);
  msg::ErrorReport e;
  e.request_id(request_id);
  e.schema_version(msg::CURRENT_SCHEMA_VERSION);
  e.source("gateway");
  e.field(field);
  e.message(message);
  e.reported_unix_ns(services::UnixNanoseconds());
  (void)error_writer_->Write(e);
  (void)done_writer_->Write(DoneSample(request_id, msg::DONE_REJECTED, field + ": " + message));
  // The empty id is one instance whatever the number of such requests: nothing to forget.
  if (!request_id.empty() && rejected_.insert(request_id).second)
    forget_queue_.push_back({Clock::now() + config_.forget_after, request_id, true, false});
}

void GatewayService::OnRequest(const msg::PlanRequest& r) {
  if (role_ != Role::kActive) {
    // The active gateway answers it; this one only remembers it, to resume it if that one dies.
    if (services::CheckIds(r) || requests_.count(r.request_id()) || finished_ids_.count(r.request_id())) return;
    followed_.try_emplace(r.request_id(), Followed{r, services::UnixNanoseconds(), std::nullopt});
    return;
  }
  Admit(r, services::UnixNanoseconds(), nullptr);
}

void GatewayService::Admit(const msg::PlanRequest& r, uint64_t received_unix_ns, const msg::BestPlan* given_seed) {
  // The active gateway's best plan, if it had one before this gateway took the request over.
  std::optional<msg::BestPlan> followed;
  if (auto f = followed_best_.find(r.request_id()); f != followed_best_.end()) {
    followed = std::move(f->second);
    followed_best_.erase(f);
  }
  const msg::BestPlan* seed = given_seed ? given_seed : followed ? &*followed : nullptr;
  // Ids first, before any state or instance: a request id over the bound is answered under its
  // bounded form (services::BoundedId), the only key it can have.
  if (auto bad = services::CheckIds(r)) return Reject(services::BoundedId(r.request_id()), bad->field, bad->message);
  if (requests_.count(r.request_id()) || finished_ids_.count(r.request_id())) {
    spdlog::debug("request {} already accepted; duplicate sample ignored", r.request_id());
    return;
  }
  auto checked = CheckRequest(r, config_.portfolio);
  if (auto* bad = std::get_if<RequestRefusal>(&checked)) return Reject(r.request_id(), bad->field, bad->message);
  if (auto q = quarantined_.find(cito::Fnv1a64Hex(r.problem_yaml())); q != quarantined_.end())
    return Reject(r.request_id(), "problem_yaml", "the same problem was " + q->second);
  RequestState st;
  st.request = r;
  st.portfolio = std::get<PortfolioConfig>(std::move(checked));
  // The deadline counts from the first receipt, across a restart or a takeover.
  const uint64_t now_unix = services::UnixNanoseconds();
  const auto received = Clock::now() - std::chrono::nanoseconds(now_unix > received_unix_ns ? now_unix - received_unix_ns : 0);
  if (r.deadline_s() > 0)
    st.deadline = received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(r.deadline_s()));
  RequestState& added = requests_.emplace(r.request_id(), std::move(st)).first->second;
  open_[r.request_id()] = &added;
  if (seed && seed->final_plan()) {
    // Its final best plan was out before the restart: the same answer again, no new solve.
    if (!ParseProblemOf(added)) return;
    Seed(added, *seed);
    if (added.selector.best()) return Finish(added, msg::DONE_ALL_FINISHED, "finished before the gateway restarted");
  }
  if (!r.warm_start_json().empty()) {
    // The request brings its own guess: that is the warm candidate.
    msg::WarmStartCandidate own;
    own.kind("request");
    own.plan_json(r.warm_start_json());
    Expand(added, {&own});
  } else if (warm_ && warm_->Ask(r.request_id(), r.problem_yaml(), config_.warmstart_candidates)) {
    added.warm_until = Clock::now() + config_.warmstart_window;
    spdlog::debug("request {}: asked the warm-start service", r.request_id());
  } else {
    Expand(added, {});
  }
  // The problem is parsed after the jobs are written: the workers parse and solve it meanwhile, so
  // the gateway's parse (which only the re-verification of results needs) is off the request's
  // critical path.
  if (added.problem.model_name().empty() && !ParseProblemOf(added)) return;
  if (seed && !seed->final_plan()) Seed(added, *seed);
  if (store_) {
    try {  // off the critical path too: the jobs are out
      store_->Save(ToStored(r, received_unix_ns));
    } catch (const std::exception& e) {
      spdlog::warn("request {}: not kept for a restart: {}", r.request_id(), e.what());
    }
  }
}

bool GatewayService::ParseProblemOf(RequestState& added) {
  // A problem that does not parse withdraws the request: its workers drop the jobs on the
  // RequestDone, and their error results find no request.
  const msg::PlanRequest r = added.request;
  try {
    added.problem = cito::ParseProblem(r.problem_yaml(), "problem_yaml");
    if (config_.verify)
      added.referee_problem =
          std::make_shared<const cito::ProblemDefinition>(cito::ParseProblem(r.problem_yaml(), "problem_yaml"));
    return true;
  } catch (const cito::ProblemError& e) {
    Withdraw(added);
    // "problem_yaml: horizon.steps" / "must be a positive integer".
    const std::string field = e.field() == "problem_yaml" ? e.field() : "problem_yaml: " + e.field();
    Reject(r.request_id(), field, e.message());
  } catch (const std::exception& e) {  // the request must not stay without its problem
    Withdraw(added);
    Reject(r.request_id(), "problem_yaml", e.what());
  }
  return false;
}

void GatewayService::Seed(RequestState& st, const msg::BestPlan& b) {
  Candidate c;
  c.job_id = b.job_id();
  c.origin = {b.variant_index(), b.worker_id(), static_cast<int>(b.strategy()), static_cast<int>(b.backend())};
  try {
    // Re-verified as any result: it is a sample from the domain (or a file) like any other.
    c.plan = cito::PlanFromJson(b.plan_json());
    const cito::PlanCheck claimed = c.plan.check;
    c.plan.check = cito::CheckPlanOf(st.problem, c.plan);
    const bool rewritten = cito::RecomputeDerivedFields(st.problem, c.plan);
    const cito::TaskCheck task = cito::CheckTaskOf(st.problem, c.plan);
    if (!task.ok()) c.plan.check.valid = false;
    c.cost = task.cost;
    if (c.plan.check == claimed && !rewritten) c.plan_json = b.plan_json();
  } catch (const std::exception& e) {
    spdlog::warn("request {}: its earlier best plan is unusable: {}", st.request.request_id(), e.what());
    return;
  }
  c.referee = FromRefereeNumbers(b.referee());
  st.revision = std::max(st.revision, b.revision());  // clients see the revisions go on
  const bool valid = c.plan.check.valid && std::isfinite(c.cost);
  st.seeded += valid ? 1 : 0;  // not one of this gateway's variants
  st.selector.Offer(std::move(c));
  spdlog::info("request {}: resumed from its best plan {} (revision {}, {})", st.request.request_id(), b.job_id(),
               b.revision(), valid ? "valid" : "not valid: ignored");
}

void GatewayService::Withdraw(RequestState& st) {
  for (auto& [job_id, js] : st.jobs) {
    ReleaseJob(js);
    job_request_.erase(job_id);
    // Its worker drops the job on the RequestDone and may never report it: free the slot now (a
    // late result of it finds no request and no slot).
    workers_.Complete(job_id);
  }
  if (store_) store_->Remove(st.request.request_id());
  open_.erase(st.request.request_id());
  requests_.erase(st.request.request_id());
}

void GatewayService::Expand(RequestState& st, const std::vector<const msg::WarmStartCandidate*>& warm) {
  st.warm_until.reset();
  const msg::PlanRequest& r = st.request;
  // Only with --weigh-gaits does the request's text get a YAML parse here, on the way to its jobs
  // (the full parse comes after them), and only when it mentions phases at all.
  const bool gait_given = st.portfolio.weigh_gaits && r.problem_yaml().find("phases") != std::string::npos &&
                          cito::HasContactPhases(r.problem_yaml());
  const auto variants = ExpandPortfolio(r.request_id(), st.portfolio, static_cast<int>(warm.size()),
                                        services::kMaxIdBytes, gait_given);
  for (size_t i = 0; i < variants.size(); ++i) {
    const Variant& v = variants[i];
    msg::Job job;
    job.job_id(v.job_id);
    job.schema_version(msg::CURRENT_SCHEMA_VERSION);
    job.request_id(r.request_id());
    job.variant_index(static_cast<uint32_t>(i));
    job.problem_yaml(v.discover_gait ? cito::WithContactPhases(r.problem_yaml(), {}) : r.problem_yaml());
    job.strategy(services::ToStrategy(v.strategy));
    job.backend(services::ToBackend(v.backend));
    std::string start = "cold";
    if (v.warm_candidate >= 0) {
      const msg::WarmStartCandidate& c = *warm[static_cast<size_t>(v.warm_candidate)];
      job.warm_start_json(c.plan_json());
      start = "warm " + c.kind();
      for (size_t s = 0; s < c.source_ids().size(); ++s)
        start += (s ? ", " : " from ") + c.source_ids()[s] +
                 (s < c.distances().size() ? fmt::format(" (d {:.3g})", c.distances()[s]) : "");
    }
    if (v.discover_gait) start += ", the request's gait dropped: discovered";
    job.seed(v.seed);
    JobState& js = st.jobs[v.job_id];
    js.job = std::move(job);
    js.start = std::move(start);
    st.pending.push_back(v.job_id);
    job_request_[v.job_id] = r.request_id();
  }
  spdlog::info("request {} ({}): {} variants{}", r.request_id(), cito::Excerpt(r.problem_name(), 256), variants.size(),
               warm.empty() ? "" : fmt::format(" ({} warm)", std::count_if(variants.begin(), variants.end(), [](const Variant& v) {
                 return v.warm_candidate >= 0;
               })));
  Dispatch();  // now, not after the rest of the event batch
}

void GatewayService::OnWarmStartReply(const msg::WarmStartReply& reply) {
  if (auto bad = services::CheckIds(reply)) {
    spdlog::warn("warm-start reply refused: {}: {}", bad->field, bad->message);
    return;
  }
  auto it = requests_.find(reply.request_id());
  if (it == requests_.end() || !it->second.warm_until) return;  // too late: it solves cold, or it is done
  std::vector<const msg::WarmStartCandidate*> usable;  // point into the reply: no copies
  for (const auto& c : reply.candidates()) {
    try {
      (void)cito::PlanFromJson(c.plan_json());  // a broken candidate must not cost a job
      usable.push_back(&c);
    } catch (const std::exception& e) {
      spdlog::warn("request {}: warm-start candidate from {} ignored: {}", reply.request_id(), reply.service_id(),
                   e.what());
    }
  }
  spdlog::info("request {}: {} warm-start candidate(s) from {} ({} entries, {:.1f} ms){}{}", reply.request_id(),
               usable.size(), reply.service_id(), reply.library_size(), 1e3 * reply.compute_time_s(),
               reply.message().empty() ? "" : ": ", reply.message());
  Expand(it->second, usable);
}

void GatewayService::CheckWarmStartWindows(Clock::time_point now) {
  for (auto& [id, st] : open_)
    if (st->warm_until && now >= *st->warm_until) {
      spdlog::warn("request {}: no warm-start reply within {} ms: solving cold", id, config_.warmstart_window.count());
      Expand(*st, {});
    }
}

void GatewayService::Dispatch() {
  for (auto& [id, open] : open_) {
    RequestState& st = *open;
    while (!st.pending.empty()) {
      if (st.finished.count(st.pending.front())) {  // answered while requeued (an earlier attempt's result)
        st.pending.pop_front();
        continue;
      }
      JobState& js = st.jobs.at(st.pending.front());
      const auto worker = workers_.PickWorker(js.unconfirmed_by);
      if (!worker) return;  // every live worker is busy
      st.pending.pop_front();
      msg::Job& job = js.job;
      job.worker_id(*worker);
      job.assigned_unix_ns(services::UnixNanoseconds());
      workers_.Assign(job.job_id(), *worker);
      spdlog::info("job {} -> {} (attempt {}, {})", job.job_id(), *worker, job.attempt(), js.start);
      services::TracePoint("gw_job_write", job.job_id());
      js.written = job_writer_->Write(job) || js.written;
      services::TracePoint("gw_job_written", job.job_id());
      js.confirm_by = Clock::now() + config_.start_timeout;
    }
  }
}

void GatewayService::Requeue(const std::vector<std::string>& jobs, const char* why, bool worker_died) {
  std::vector<RequestState*> to_quarantine;
  for (const auto& job_id : jobs) {
    auto r = job_request_.find(job_id);
    if (r == job_request_.end()) continue;
    auto& st = requests_.at(r->second);
    if (st.done || st.finished.count(job_id)) continue;
    auto& js = st.jobs.at(job_id);
    if (worker_died && st.killed_workers.insert(js.job.worker_id()).second &&
        st.killed_workers.size() == kQuarantineAfterKills) {
      to_quarantine.push_back(&st);
      continue;
    }
    js.job.attempt(js.job.attempt() + 1);
    js.confirm_by.reset();
    spdlog::warn("job {} requeued ({}), attempt {}", job_id, why, js.job.attempt());
    st.pending.push_front(job_id);
  }
  for (RequestState* st : to_quarantine) Quarantine(*st);
}

void GatewayService::Quarantine(RequestState& st) {
  std::string workers;
  for (const std::string& w : st.killed_workers) workers += (workers.empty() ? "" : ", ") + w;
  const std::string why = fmt::format("quarantined: planners {} died running its jobs; not dispatched again", workers);
  spdlog::error("request {}: {}", st.request.request_id(), why);
  const std::string problem = cito::Fnv1a64Hex(st.request.problem_yaml());
  if (quarantined_.emplace(problem, why).second) quarantined_order_.push_back(problem);
  while (quarantined_order_.size() > config_.max_finished_ids) {
    quarantined_.erase(quarantined_order_.front());
    quarantined_order_.pop_front();
  }
  Finish(st, msg::DONE_FAILED, why);
}

void GatewayService::CheckStartConfirmations(Clock::time_point now) {
  std::vector<std::string> expired;
  for (const auto& [id, st] : open_) {
    for (const auto& [job_id, js] : st->jobs)
      if (js.confirm_by && now >= *js.confirm_by) expired.push_back(job_id);
  }
  for (const auto& job_id : expired) {
    auto& st = requests_.at(job_request_.at(job_id));
    auto& js = st.jobs.at(job_id);
    const std::string worker = js.job.worker_id();
    js.confirm_by.reset();
    if (st.done || st.finished.count(job_id) || workers_.WorkerOf(job_id) != worker) continue;
    spdlog::warn("job {} not confirmed by {} within {} ms", job_id, worker, config_.start_timeout.count());
    workers_.Complete(job_id);  // the worker never took it: its slot is free
    js.unconfirmed_by.insert(worker);
    Requeue({job_id}, "start not confirmed");
  }
}

void GatewayService::OnWorkerStatus(const msg::WorkerStatus& s) {
  if (s.state() == msg::WORKER_STOPPED || s.state() == msg::WORKER_DRAINING) {
    if (workers_.alive(s.worker_id())) {
      spdlog::info("worker {} leaves", s.worker_id());
      // A draining worker finishes (or cancels) its job and reports it; only
      // jobs it never reports are requeued, when it stops.
      if (s.state() == msg::WORKER_STOPPED) Requeue(workers_.Remove(s.worker_id()), "its worker stopped");
    }
    return;
  }
  if (!workers_.alive(s.worker_id())) spdlog::info("worker {} joined", s.worker_id());
  workers_.Heartbeat(s.worker_id(), static_cast<int>(s.capacity()), Clock::now());
  // The start confirmation: the worker shows the job it runs.
  if (s.current_job_id().empty()) return;
  auto r = job_request_.find(s.current_job_id());
  if (r == job_request_.end()) return;
  RequestState& st = requests_.at(r->second);
  auto& js = st.jobs.at(s.current_job_id());
  if (!st.done && !st.finished.count(s.current_job_id()) && !workers_.WorkerOf(s.current_job_id()) &&
      workers_.JobsOf(s.worker_id()) == 0 && Clock::now() - active_since_ < kAdoptionWindow) {
    // It runs a job of ours that no worker holds: one an earlier gateway (killed, or the active one
    // this gateway took over from) assigned it under the same id. Adopted, not dispatched again: its
    // result counts, and the busy worker gets no second job that would time out behind it. Only
    // in the first seconds after activation, when a worker's first heartbeats show what it runs
    // (it is offered jobs from its second one): later no worker runs a job of ours unassigned,
    // and a forged status must not pull pending jobs to a participant that never solves them.
    if (auto p = std::find(st.pending.begin(), st.pending.end(), s.current_job_id()); p != st.pending.end()) {
      st.pending.erase(p);
      js.job.worker_id(s.worker_id());
      workers_.Assign(s.current_job_id(), s.worker_id());
      spdlog::info("job {}: adopted from {} (it runs it for an earlier gateway)", s.current_job_id(), s.worker_id());
      return;
    }
  }
  if (js.confirm_by && js.job.worker_id() == s.worker_id()) {
    js.confirm_by.reset();
    spdlog::debug("job {} started on {}", s.current_job_id(), s.worker_id());
  }
}

void GatewayService::OnWorkerGone(const std::string& worker) {
  if (!workers_.alive(worker)) return;
  spdlog::warn("worker {} lost (no writer alive)", worker);
  Requeue(workers_.Remove(worker), "its worker is gone", true);
}

void GatewayService::ReleaseJob(JobState& js) {
  // Unregister (and so dispose) the job instance: the writer drops its copy and stops sending it to
  // workers that join later. Never written again afterwards (keys are single-use, docs/topics.md).
  if (!js.written || js.released) return;
  js.released = true;
  (void)job_writer_->Unregister(js.job);
}

std::optional<GatewayService::PendingReferee> GatewayService::OnResult(const msg::JobResult& r, const Writer& writer) {
  if (auto bad = services::CheckIds(r)) {  // no job of ours has such an id: nothing to answer
    spdlog::warn("job result refused: {}: {}", bad->field, bad->message);
    return std::nullopt;
  }
  auto req = requests_.find(r.request_id());
  if (req == requests_.end()) {
    // A result of a forgotten request (e.g. a job cancelled after the deadline): only its worker's slot.
    if (workers_.WorkerOf(r.job_id()) == r.worker_id()) workers_.Complete(r.job_id());
    return std::nullopt;
  }
  RequestState& st = req->second;
  auto job = st.jobs.find(r.job_id());
  if (job == st.jobs.end() || st.finished.count(r.job_id())) return std::nullopt;  // unknown or already counted
  JobState& js = job->second;
  // A result from a worker the job is no longer assigned to is stale (its worker was given up on).
  // From the assigned worker any attempt counts: an earlier one is the same job solved (the job was
  // requeued to the same worker, e.g. not confirmed in time because it was busy), and a worker
  // solves each job once (planner's JobQueue). Requiring the newest attempt here left a request
  // that a single busy worker could never finish.
  if (r.worker_id() != js.job.worker_id()) return std::nullopt;
  if (r.attempt() != js.job.attempt())
    spdlog::debug("job {}: result of attempt {} taken for attempt {}", r.job_id(), r.attempt(), js.job.attempt());
  // Only the assigned worker's own participant may answer (its WorkerStatus writer's GUID prefix):
  // anyone can read the Job topic and claim to be that worker.
  if (auto w = worker_writers_.find(r.worker_id()); w == worker_writers_.end() || !(w->second == writer)) {
    spdlog::warn("job {}: result refused: not written by worker {}'s participant", r.job_id(), r.worker_id());
    return std::nullopt;
  }
  workers_.Complete(r.job_id());
  js.confirm_by.reset();
  if (r.status() == msg::SOLVE_CANCELLED && !st.done) {
    // The worker shut down mid-solve: run the variant elsewhere.
    Requeue({r.job_id()}, "cancelled by its worker");
    return std::nullopt;
  }
  st.finished.insert(r.job_id());
  Candidate c;
  c.job_id = r.job_id();
  c.origin = {js.job.variant_index(), js.job.worker_id(), static_cast<int>(js.job.strategy()),
              static_cast<int>(js.job.backend())};
  if (!r.plan_json().empty()) {
    try {
      c.plan = cito::PlanFromJson(r.plan_json());
      const cito::PlanCheck claimed = c.plan.check;
      // Never trust the worker's numbers: recompute validity here.
      c.plan.check = cito::CheckPlanOf(st.problem, c.plan);
      // The quadruped's lambda_n, phi, ... follow from its impulses: a sender's own are not kept.
      const bool rewritten = cito::RecomputeDerivedFields(st.problem, c.plan);
      // ... and whether it solves this request's task: start, goal, horizon, limits, model, cost.
      const cito::TaskCheck task = cito::CheckTaskOf(st.problem, c.plan);
      if (!task.ok()) {
        std::string why;
        for (const std::string& f : task.failures) why += (why.empty() ? "" : "; ") + f;
        spdlog::warn("job {} from {}: does not meet the request: {}", r.job_id(), r.worker_id(), cito::Excerpt(why, 400));
        c.plan.check.valid = false;
      }
      c.cost = task.cost;  // what selection compares: the trajectory's cost, not the claim
      services::TracePoint("gw_verified", r.job_id());
      // The worker's JSON already says what the gateway found: publish it as is (no second
      // serialization of a plan that can be 300 kB). Otherwise PublishBest writes the gateway's.
      if (c.plan.check == claimed && !rewritten) c.plan_json = r.plan_json();
    } catch (const std::exception& e) {
      spdlog::warn("job {}: unusable plan from {}: {}", r.job_id(), r.worker_id(), e.what());
      c.plan = cito::Plan{};
      c.plan.status = "error";
    }
  } else {
    c.plan.status = services::FromSolveStatus(r.status());
  }
  spdlog::info("job {} from {}: {} cost {:.6g} ({}, {} iterations, {}; claimed {:.6g})", r.job_id(), r.worker_id(),
               c.plan.status, c.cost, c.plan.check.valid ? "valid" : "not valid", r.iterations(), js.start, c.plan.cost);
  // After the best plan: unregistering the job's instance is a DDS write to its worker that the
  // client need not wait for (it was 0.13 ms of the result's critical path, pipeline bench).
  struct ReleaseAtExit {
    GatewayService* self;
    JobState& js;
    ~ReleaseAtExit() { self->ReleaseJob(js); }
  } release{this, js};
  if (st.deadline_waits_for_referee) {
    // The deadline passed while earlier results were being judged: this one came too late.
    spdlog::info("job {}: arrived after the deadline of {}; not considered", r.job_id(), r.request_id());
    return std::nullopt;
  }
  if (!config_.verify) {
    c.referee.reason = "verification off (footfall-gateway --verify off)";
  } else if (c.plan.check.valid && st.referee_problem) {
    st.refereeing.insert(r.job_id());
    PendingReferee pending{r.request_id(), std::move(c), st.referee_problem, {}};
    if (r.plan_json().find("\"input_interpolation\"") != std::string::npos) pending.interpolation_json = r.plan_json();
    return pending;
  } else {
    c.referee.reason = "not run: the plan is not valid (CheckPlan)";
  }
  Conclude(st, std::move(c));
  return std::nullopt;
}

void GatewayService::RunRefereeOf(PendingReferee& p) {
  std::lock_guard<std::mutex> lock(referee_mutex_);
  p.candidate.referee = JudgeWithReferee(*p.problem, p.candidate.plan, p.interpolation_json, config_.referee);
  services::TracePoint("gw_refereed", p.candidate.job_id);
}

void GatewayService::OnRefereed(PendingReferee p) {
  const RefereeVerdict& v = p.candidate.referee;
  spdlog::info("job {}: referee {} in {:.0f} ms (defect {:.3g} m, base error {:.3g} m){}{}", p.candidate.job_id,
               ToString(v.kind), 1e3 * v.time_s, v.max_defect_m, v.max_base_error_m, v.reason.empty() ? "" : ": ",
               v.reason);
  auto req = requests_.find(p.request_id);
  if (req == requests_.end()) return;  // forgotten meanwhile
  RequestState& st = req->second;
  st.refereeing.erase(p.candidate.job_id);
  Conclude(st, std::move(p.candidate));
  if (!st.done && st.deadline_waits_for_referee && st.refereeing.empty())
    Finish(st, msg::DONE_DEADLINE,
           st.selector.best() ? "deadline: best so far published" : "deadline passed with no valid plan");
}

void GatewayService::Conclude(RequestState& st, Candidate c) {
  if (!st.done && !st.deadline_passed && !st.deadline_waits_for_referee) MaybeRefineGait(st, c);
  const bool improved = st.selector.Offer(std::move(c));
  if (st.done || st.deadline_waits_for_referee) return;
  if (st.finished.size() == st.jobs.size() && st.refereeing.empty()) {
    // The last variant: Finish publishes one final best plan (not a revision and then the same as final).
    Finish(st, st.selector.best() ? msg::DONE_ALL_FINISHED : msg::DONE_FAILED,
           std::to_string(st.selector.valid() - st.seeded) + " of " + std::to_string(st.jobs.size()) + " variants valid");
  } else if (improved) {
    PublishBest(st, false);
  }
}

void GatewayService::MaybeRefineGait(RequestState& st, const Candidate& c) {
  if (!st.portfolio.weigh_gaits || st.gait_refined || st.problem.model_name().empty()) return;
  if (!st.problem.spec.contact_schedule.empty()) return;  // the request gives its gait
  auto origin = st.jobs.find(c.job_id);
  // Only a plan of one of this gateway's contact-implicit jobs (decided by the job, not by what
  // the result says of itself) that is valid here. One the referee fails is refined too: the
  // refinement is another trajectory with the same gait, judged on its own.
  if (origin == st.jobs.end() || cito::HasContactPhases(origin->second.job.problem_yaml())) return;
  if (!c.plan.check.valid) return;
  const cito::CitoSpec& spec = st.problem.spec;
  const auto phases = cito::PhasesOfSchedule(
      cito::ScheduleFromPlan(c.plan, cito::DiscoveredContactImpulse(st.problem)), spec.dt);
  std::string yaml;
  try {
    yaml = cito::WithContactPhases(st.request.problem_yaml(), phases);
    (void)cito::ParseProblem(yaml, "refinement");  // e.g. a standing contact whose last step carries nothing
  } catch (const std::exception& e) {
    spdlog::info("request {}: the gait of job {} gives no phase-based refinement: {}", st.request.request_id(),
                 c.job_id, e.what());
    return;
  }
  st.gait_refined = true;
  const msg::Job& from = origin->second.job;
  const uint32_t index = static_cast<uint32_t>(st.jobs.size());
  msg::Job job;
  job.job_id(cito::DerivedText(st.request.request_id(), "/" + std::to_string(index), services::kMaxIdBytes));
  job.schema_version(msg::CURRENT_SCHEMA_VERSION);
  job.request_id(st.request.request_id());
  job.variant_index(index);
  job.problem_yaml(std::move(yaml));
  job.strategy(from.strategy());
  job.backend(from.backend());
  job.warm_start_json(c.plan_json.empty() ? cito::PlanToJson(c.plan, -1) : c.plan_json);
  const std::string job_id = job.job_id();
  JobState& js = st.jobs[job_id];
  js.job = std::move(job);
  js.start = "warm, phase-based refinement of " + c.job_id + "'s gait";
  st.pending.push_back(job_id);
  job_request_[job_id] = st.request.request_id();
  spdlog::info("request {}: job {} refines the gait of job {} ({} contact phases)", st.request.request_id(), job_id,
               c.job_id, phases.empty() ? 0 : phases[0].size());
  Dispatch();
}

void GatewayService::OnCancel(const msg::CancelRequest& c, const Writer& from) {
  if (auto bad = services::CheckIds(c)) {
    spdlog::warn("cancel refused: {}: {}", bad->field, bad->message);
    return;
  }
  auto it = open_.find(c.request_id());
  if (it == open_.end()) {
    spdlog::debug("cancel of {}: not an open request; ignored", c.request_id());
    return;
  }
  RequestState& st = *it->second;
  // Anyone may write a CancelRequest (with DDS Security, anyone with a client certificate): only
  // the request's own participant and client id stop it (the client id alone for a request that did
  // not come in as a sample, e.g. one resumed after a restart).
  if ((st.submitter && !(*st.submitter == from)) || c.client_id() != st.request.client_id()) {
    spdlog::warn("cancel of {} refused: not from the participant and client that submitted it", c.request_id());
    return;
  }
  Finish(st, msg::DONE_CANCELLED, st.selector.best() ? "cancelled by the client: best so far published"
                                                     : "cancelled by the client");
}

void GatewayService::CheckDeadlines() {
  const auto now = Clock::now();
  std::vector<RequestState*> due;  // (Finish closes a request: not while iterating open_)
  for (auto& [id, st] : open_)
    if (!st->deadline_passed && st->deadline && now >= *st->deadline) due.push_back(st);
  for (RequestState* open : due) {
    RequestState& st = *open;
    st.deadline_passed = true;
    if (st.request.improve_after_deadline()) {
      if (st.selector.best()) PublishBest(st, false);  // best so far; later ones are flagged
      continue;
    }
    if (!st.refereeing.empty()) {
      // Valid results that came in before the deadline are being judged: the request ends when
      // their referee runs do (each takes a bounded time, docs/referee.md), not without them.
      spdlog::info("request {}: deadline; waiting for {} referee run(s)", st.request.request_id(), st.refereeing.size());
      st.deadline_waits_for_referee = true;
      st.pending.clear();  // no new jobs for a request that only waits to end
      continue;
    }
    Finish(st, msg::DONE_DEADLINE,
           st.selector.best() ? "deadline: best so far published" : "deadline passed with no valid plan");
  }
}

msg::BestPlan GatewayService::PublishBest(RequestState& st, bool final_plan) {
  const Candidate& b = *st.selector.best();
  msg::BestPlan best;
  best.request_id(st.request.request_id());
  best.schema_version(msg::CURRENT_SCHEMA_VERSION);
  best.revision(++st.revision);
  best.job_id(b.job_id);
  best.variant_index(b.origin.variant_index);
  best.worker_id(b.origin.worker_id);
  best.strategy(static_cast<msg::Strategy>(b.origin.strategy));
  best.backend(static_cast<msg::Backend>(b.origin.backend));
  best.status(services::ToSolveStatus(b.plan.status, b.plan.message));
  best.cost(b.cost);  // the gateway's recomputation, never the worker's claim
  best.check(services::ToCheckNumbers(b.plan.check));
  best.referee(ToRefereeNumbers(b.referee));
  best.final_plan(final_plan);
  best.improved_after_deadline(st.deadline_passed && !final_plan && st.revision > 1);
  best.plan_json(b.plan_json.empty() ? cito::PlanToJson(b.plan, -1) : b.plan_json);
  best.published_unix_ns(services::UnixNanoseconds());
  // A revision is on disk before anyone can see it: a gateway killed right after resumes from it. (The
  // final one is remembered after the RequestDone, off the client's critical path: a crash in
  // between is answered from the request file by solving again.)
  if (!final_plan) Remember(best);
  if (final_plan) services::TracePoint("gw_best_write", best.request_id());
  (void)best_writer_->Write(best);
  if (final_plan) services::TracePoint("gw_best_written", best.request_id());
  return best;
}

void GatewayService::Finish(RequestState& st, msg::DoneReason reason, const std::string& given_detail) {
  std::string detail = given_detail;
  if (config_.verify) {
    detail += fmt::format(", {} pass the referee", st.selector.passed());
    if (st.selector.best() && st.selector.best()->referee.kind != RefereeVerdict::Kind::kPass) {
      const RefereeVerdict& v = st.selector.best()->referee;
      detail += "; no plan passed the referee: best plan's verdict " + std::string(ToString(v.kind));
      spdlog::warn("request {}: no plan passed the referee; publishing the best {} plan ({}): {}",
                   st.request.request_id(), v.kind == RefereeVerdict::Kind::kFail ? "failing" : "unjudged",
                   st.selector.best()->job_id, v.reason);
    }
  }
  st.done = true;
  st.pending.clear();
  st.warm_until.reset();  // a reply that comes now adds no jobs
  open_.erase(st.request.request_id());
  std::optional<msg::BestPlan> best;
  if (st.selector.best()) best = PublishBest(st, true);  // before the RequestDone that ends the request
  msg::RequestDone d = DoneSample(st.request.request_id(), reason, detail);
  d.best_job_id(st.selector.best() ? st.selector.best()->job_id : "");
  d.jobs_total(static_cast<uint32_t>(st.jobs.size()));
  d.jobs_succeeded(static_cast<uint32_t>(st.selector.valid() - st.seeded));
  (void)done_writer_->Write(d);
  spdlog::info("request {} done: {}", st.request.request_id(), detail);
  // Jobs still out (the deadline passed; their workers cancel them on the RequestDone) are over too.
  for (auto& [job_id, js] : st.jobs) {
    ReleaseJob(js);
    js.confirm_by.reset();
  }
  forget_queue_.push_back({Clock::now() + config_.forget_after, st.request.request_id(), false, false});
  if (best) Remember(*best);  // after the RequestDone: the client need not wait for the disk
  // A crash before this line resumes the request: a final best plan remembered ends it at once.
  if (store_) store_->Remove(st.request.request_id());
}

void GatewayService::RememberFinishedId(const std::string& request_id) {
  if (!finished_ids_.insert(request_id).second) return;
  finished_order_.push_back(request_id);
  while (finished_order_.size() > config_.max_finished_ids) {
    finished_ids_.erase(finished_order_.front());
    finished_order_.pop_front();
  }
}

void GatewayService::Forget(Clock::time_point now) {
  if (drop_followed_best_at_ && now >= *drop_followed_best_at_) {
    followed_best_.clear();  // their requests were never resent
    drop_followed_best_at_.reset();
  }
  while (!forget_queue_.empty() && forget_queue_.front().at <= now) {
    const ToForget f = std::move(forget_queue_.front());
    forget_queue_.pop_front();
    msg::RequestDone done_key;
    done_key.request_id(f.request_id);
    msg::BestPlan best_key;
    best_key.request_id(f.request_id);
    if (f.rejected) {
      msg::ErrorReport error_key;
      error_key.request_id(f.request_id);
      (void)error_writer_->Unregister(error_key);
      (void)done_writer_->Unregister(done_key);
      rejected_.erase(f.request_id);
    } else if (f.best_plan) {  // republished from state_dir: only the BestPlan instance
      if (requests_.count(f.request_id)) continue;  // asked again meanwhile: that request owns it now
      (void)best_writer_->Unregister(best_key);
    } else {
      auto it = requests_.find(f.request_id);
      if (it == requests_.end()) continue;
      if (it->second.revision > 0) (void)best_writer_->Unregister(best_key);
      (void)done_writer_->Unregister(done_key);
      Withdraw(it->second);
    }
    RememberFinishedId(f.request_id);
    spdlog::info("request {} forgotten", f.request_id);
  }
}

// ---- best plans that survive a gateway restart ----
namespace {
std::string SafeFileName(const std::string& id) {
  std::string s;
  for (char c : id) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s;
}
}  // namespace

void GatewayService::Remember(const msg::BestPlan& best) {
  if (config_.state_dir.empty()) return;
  namespace fs = std::filesystem;
  try {
    fs::create_directories(config_.state_dir);
    const fs::path path = config_.state_dir / (SafeFileName(best.request_id()) + ".bestplan");
    const fs::path tmp = path.string() + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary);
      // request id, job id, flags (then the recomputed cost), worker, the plan JSON, the verdict (one line each)
      out << best.request_id() << "\n"
          << best.job_id() << "\n"
          << best.revision() << " " << best.variant_index() << " " << static_cast<int>(best.strategy()) << " "
          << static_cast<int>(best.backend()) << " " << static_cast<int>(best.status()) << " "
          << best.final_plan() << " " << best.improved_after_deadline() << " "
          << fmt::format("{:.17g}", best.cost()) << "\n"
          << best.worker_id() << "\n"
          << best.plan_json() << "\n"
          << VerdictJson(FromRefereeNumbers(best.referee())) << "\n";
      if (!out) throw std::runtime_error("write failed");
    }
    fs::rename(tmp, path);  // atomic: a crash leaves the old file or the new one
    std::vector<fs::directory_entry> files;
    for (const auto& e : fs::directory_iterator(config_.state_dir))
      if (e.path().extension() == ".bestplan") files.push_back(e);
    if (files.size() > config_.max_remembered) {
      std::sort(files.begin(), files.end(),
                [](const auto& a, const auto& b) { return a.last_write_time() < b.last_write_time(); });
      for (size_t i = 0; i + config_.max_remembered < files.size(); ++i) fs::remove(files[i].path());
    }
  } catch (const std::exception& e) {
    spdlog::warn("cannot remember best plan of {} in {}: {}", best.request_id(), config_.state_dir.string(),
                 e.what());
  }
}

void GatewayService::LoadRemembered() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(config_.state_dir, ec)) return;
  for (const auto& e : fs::directory_iterator(config_.state_dir, ec)) {
    if (e.path().extension() != ".bestplan") continue;
    try {
      std::ifstream in(e.path(), std::ios::binary);
      std::string request_id, job_id, flags, worker, plan_json;
      std::getline(in, request_id);
      std::getline(in, job_id);
      std::getline(in, flags);
      std::getline(in, worker);
      std::getline(in, plan_json);
      std::string verdict_line;
      // A file written before the referee has no verdict line: its plan was never judged.
      RefereeVerdict verdict;
      verdict.reason = "remembered by a gateway without the referee";
      if (std::getline(in, verdict_line) && !verdict_line.empty()) verdict = VerdictFromJson(verdict_line);
      std::istringstream f(flags);
      unsigned revision, variant;
      int strategy, backend, status, final_plan, after;
      if (!(f >> revision >> variant >> strategy >> backend >> status >> final_plan >> after))
        throw std::runtime_error("corrupt header");
      const cito::Plan plan = cito::PlanFromJson(plan_json);  // refuses a truncated file
      double cost = plan.cost;  // files of an older gateway: the plan's claim
      if (double recomputed; f >> recomputed) cost = recomputed;
      msg::BestPlan best;
      best.request_id(request_id);
      best.schema_version(msg::CURRENT_SCHEMA_VERSION);
      best.revision(revision);
      best.job_id(job_id);
      best.variant_index(variant);
      best.worker_id(worker);
      best.strategy(static_cast<msg::Strategy>(strategy));
      best.backend(static_cast<msg::Backend>(backend));
      best.status(static_cast<msg::SolveStatus>(status));
      best.cost(cost);
      best.check(services::ToCheckNumbers(plan.check));
      best.referee(ToRefereeNumbers(verdict));
      best.final_plan(final_plan != 0);
      best.improved_after_deadline(after != 0);
      best.plan_json(plan_json);
      remembered_[request_id] = std::move(best);
    } catch (const std::exception& ex) {
      spdlog::warn("ignoring remembered best plan {}: {}", e.path().string(), ex.what());
    }
  }
}

void GatewayService::RepublishRemembered() {
  int count = 0;
  for (auto& [request_id, best] : remembered_) {
    best.published_unix_ns(services::UnixNanoseconds());
    (void)best_writer_->Write(best);
    // Late consumers get it for one grace period, as if the request had just ended.
    forget_queue_.push_back({Clock::now() + config_.forget_after, request_id, false, true});
    ++count;
  }
  if (count) spdlog::info("republished {} remembered best plan(s) from {}", count, config_.state_dir.string());
  remembered_.clear();
}

}  // namespace footfall::gateway
