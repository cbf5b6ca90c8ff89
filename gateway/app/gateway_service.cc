#include "gateway_service.h"

#include <spdlog/spdlog.h>

#include <fstream>
#include <sstream>

#include "footfall/cito/validation.h"
#include "footfall/services/conversions.h"
#include "footfall/services/signals.h"

namespace footfall::gateway {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;

GatewayService::GatewayService(services::Participant& participant, GatewayConfig config)
    : participant_(participant), config_(std::move(config)), workers_(config_.heartbeat_timeout) {
  job_writer_ = services::MakeWriter<msg::Job>(participant_);
  best_writer_ = services::MakeWriter<msg::BestPlan>(participant_);
  error_writer_ = services::MakeWriter<msg::ErrorReport>(participant_);
  done_writer_ = services::MakeWriter<msg::RequestDone>(participant_);
  request_reader_ = services::MakeReader<msg::PlanRequest>(
      participant_, {.on_sample = [this](const msg::PlanRequest& r, const dds::SampleInfo&) {
        Post([this, r] { OnRequest(r); });
      }});
  result_reader_ = services::MakeReader<msg::JobResult>(
      participant_, {.on_sample = [this](const msg::JobResult& r, const dds::SampleInfo&) {
        Post([this, r] { OnResult(r); });
      }});
  status_reader_ = services::MakeReader<msg::WorkerStatus>(
      participant_,
      {.on_sample =
           [this](const msg::WorkerStatus& s, const dds::SampleInfo& info) {
             Post([this, s, handle = info.instance_handle] {
               worker_instances_[handle] = s.worker_id();
               OnWorkerStatus(s);
             });
           },
       // The worker's writer is gone (process killed, liveliness lost): its jobs go back to the queue.
       .on_instance_state =
           [this](const dds::SampleInfo& info) {
             if (info.instance_state == dds::ALIVE_INSTANCE_STATE) return;
             Post([this, handle = info.instance_handle] {
               auto it = worker_instances_.find(handle);
               if (it != worker_instances_.end()) OnWorkerGone(it->second);
             });
           }});
  if (!config_.state_dir.empty()) RepublishRemembered();
}

void GatewayService::Post(std::function<void()> event) {
  {
    std::lock_guard<std::mutex> lock(events_mutex_);
    events_.push_back(std::move(event));
  }
  events_cv_.notify_one();
}

void GatewayService::Run() {
  spdlog::info("gateway ready on domain {}", participant_.domain_id());
  while (!services::ShutdownRequested()) {
    std::deque<std::function<void()>> batch;
    {
      std::unique_lock<std::mutex> lock(events_mutex_);
      events_cv_.wait_for(lock, 50ms, [&] { return !events_.empty(); });
      batch.swap(events_);
    }
    for (auto& e : batch) {
      try {
        e();
      } catch (const std::exception& ex) {
        // A bad sample must never take the gateway down.
        spdlog::error("gateway: event failed: {}", ex.what());
      }
    }
    Requeue(workers_.ExpireSilent(Clock::now()));
    CheckDeadlines();
    Dispatch();
  }
  (void)best_writer_->WaitForAcknowledgments(1s);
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
  msg::RequestDone d;
  d.request_id(request_id);
  d.schema_version(msg::CURRENT_SCHEMA_VERSION);
  d.reason(msg::DONE_REJECTED);
  d.detail(field + ": " + message);
  d.done_unix_ns(services::UnixNanoseconds());
  (void)done_writer_->Write(d);
}

void GatewayService::OnRequest(const msg::PlanRequest& r) {
  if (r.request_id().empty()) return Reject("", "request_id", "must not be empty");
  if (requests_.count(r.request_id())) {
    spdlog::debug("request {} already accepted; duplicate sample ignored", r.request_id());
    return;
  }
  if (r.schema_version() != msg::CURRENT_SCHEMA_VERSION)
    return Reject(r.request_id(), "schema_version",
                  "is " + std::to_string(r.schema_version()) + ", this gateway speaks " +
                      std::to_string(msg::CURRENT_SCHEMA_VERSION));
  if (!std::isfinite(r.deadline_s()) || r.deadline_s() > 86400)
    return Reject(r.request_id(), "deadline_s", "must be finite and at most one day");
  if (r.seeds_per_variant() > 64) return Reject(r.request_id(), "seeds_per_variant", "at most 64");
  RequestState st;
  st.request = r;
  try {
    st.problem = cito::ParseProblem(r.problem_yaml(), "problem_yaml");
  } catch (const cito::ProblemError& e) {
    return Reject(r.request_id(), "problem_yaml: " + e.field(), e.what());
  }
  PortfolioConfig pc = config_.portfolio;
  if (!r.strategies().empty()) pc.strategies.assign(r.strategies().begin(), r.strategies().end());
  if (!r.backends().empty()) pc.backends.assign(r.backends().begin(), r.backends().end());
  pc.seeds = std::max<int>(1, static_cast<int>(r.seeds_per_variant()));
  for (size_t i = 0; i < pc.strategies.size(); ++i) {
    try {
      (void)services::ToStrategy(pc.strategies[i]);
    } catch (const std::invalid_argument& e) {
      return Reject(r.request_id(), "strategies[" + std::to_string(i) + "]", e.what());
    }
  }
  for (size_t i = 0; i < pc.backends.size(); ++i) {
    try {
      (void)services::ToBackend(pc.backends[i]);
    } catch (const std::invalid_argument& e) {
      return Reject(r.request_id(), "backends[" + std::to_string(i) + "]", e.what());
    }
  }
  if (!r.warm_start_json().empty()) {
    try {
      (void)cito::PlanFromJson(r.warm_start_json());
    } catch (const std::exception& e) {
      return Reject(r.request_id(), "warm_start_json", e.what());
    }
  }
  // No warm-start service runs yet (a later issue): the request's own guess is the only candidate.
  const int warm_candidates = r.warm_start_json().empty() ? 0 : 1;
  const auto variants = ExpandPortfolio(r.request_id(), pc, warm_candidates);
  for (size_t i = 0; i < variants.size(); ++i) {
    const Variant& v = variants[i];
    msg::Job job;
    job.job_id(v.job_id);
    job.schema_version(msg::CURRENT_SCHEMA_VERSION);
    job.request_id(r.request_id());
    job.variant_index(static_cast<uint32_t>(i));
    job.problem_yaml(r.problem_yaml());
    job.strategy(services::ToStrategy(v.strategy));
    job.backend(services::ToBackend(v.backend));
    if (v.warm_candidate >= 0) job.warm_start_json(r.warm_start_json());
    job.seed(v.seed);
    st.jobs[v.job_id] = job;
    st.pending.push_back(v.job_id);
    job_request_[v.job_id] = r.request_id();
  }
  st.received = Clock::now();
  if (r.deadline_s() > 0)
    st.deadline = st.received + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(r.deadline_s()));
  spdlog::info("request {} ({}): {} variants", r.request_id(), r.problem_name(), variants.size());
  requests_.emplace(r.request_id(), std::move(st));
}

void GatewayService::Dispatch() {
  for (auto& [id, st] : requests_) {
    while (!st.done && !st.pending.empty()) {
      const auto worker = workers_.PickWorker();
      if (!worker) return;  // every live worker is busy
      msg::Job& job = st.jobs.at(st.pending.front());
      st.pending.pop_front();
      job.worker_id(*worker);
      job.assigned_unix_ns(services::UnixNanoseconds());
      workers_.Assign(job.job_id(), *worker);
      spdlog::info("job {} -> {} (attempt {})", job.job_id(), *worker, job.attempt());
      (void)job_writer_->Write(job);
    }
  }
}

void GatewayService::Requeue(const std::vector<std::string>& jobs) {
  for (const auto& job_id : jobs) {
    auto r = job_request_.find(job_id);
    if (r == job_request_.end()) continue;
    auto& st = requests_.at(r->second);
    if (st.done || st.finished.count(job_id)) continue;
    auto& job = st.jobs.at(job_id);
    job.attempt(job.attempt() + 1);
    spdlog::warn("job {} requeued (its worker is gone), attempt {}", job_id, job.attempt());
    st.pending.push_front(job_id);
  }
}

void GatewayService::OnWorkerStatus(const msg::WorkerStatus& s) {
  if (s.state() == msg::WORKER_STOPPED || s.state() == msg::WORKER_DRAINING) {
    if (workers_.alive(s.worker_id())) {
      spdlog::info("worker {} leaves", s.worker_id());
      // A draining worker finishes (or cancels) its job and reports it; only
      // jobs it never reports are requeued, when it stops.
      if (s.state() == msg::WORKER_STOPPED) Requeue(workers_.Remove(s.worker_id()));
    }
    return;
  }
  if (!workers_.alive(s.worker_id())) spdlog::info("worker {} joined", s.worker_id());
  workers_.Heartbeat(s.worker_id(), static_cast<int>(s.capacity()), Clock::now());
}

void GatewayService::OnWorkerGone(const std::string& worker) {
  if (!workers_.alive(worker)) return;
  spdlog::warn("worker {} lost (no writer alive)", worker);
  Requeue(workers_.Remove(worker));
}

void GatewayService::OnResult(const msg::JobResult& r) {
  auto req = requests_.find(r.request_id());
  if (req == requests_.end()) return;
  RequestState& st = req->second;
  auto job = st.jobs.find(r.job_id());
  if (job == st.jobs.end() || st.finished.count(r.job_id())) return;  // unknown or already counted
  if (r.attempt() != job->second.attempt() || r.worker_id() != job->second.worker_id()) return;  // stale
  workers_.Complete(r.job_id());
  if (r.status() == msg::SOLVE_CANCELLED && !st.done) {
    // The worker shut down mid-solve: run the variant elsewhere.
    Requeue({r.job_id()});
    return;
  }
  st.finished.insert(r.job_id());
  Candidate c;
  c.job_id = r.job_id();
  if (!r.plan_json().empty()) {
    try {
      c.plan = cito::PlanFromJson(r.plan_json());
      // Never trust the worker's numbers: recompute validity here.
      c.plan.check = cito::CheckPlan(c.plan, *st.problem.model, st.problem.spec, st.problem.settings.tolerances);
    } catch (const std::exception& e) {
      spdlog::warn("job {}: unusable plan from {}: {}", r.job_id(), r.worker_id(), e.what());
      c.plan = cito::Plan{};
      c.plan.status = "error";
    }
  } else {
    c.plan.status = services::FromSolveStatus(r.status());
  }
  spdlog::info("job {} from {}: {} cost {:.6g} ({})", r.job_id(), r.worker_id(), c.plan.status, c.plan.cost,
               c.plan.check.valid ? "valid" : "not valid");
  if (st.selector.Offer(std::move(c)) && !st.done) PublishBest(st, false);
  if (st.finished.size() == st.jobs.size() && !st.done) {
    if (st.selector.best()) PublishBest(st, true);
    Finish(st, st.selector.best() ? msg::DONE_ALL_FINISHED : msg::DONE_FAILED,
           std::to_string(st.selector.valid()) + " of " + std::to_string(st.jobs.size()) + " variants valid");
  }
}

void GatewayService::CheckDeadlines() {
  const auto now = Clock::now();
  for (auto& [id, st] : requests_) {
    if (st.done || st.deadline_passed || !st.deadline || now < *st.deadline) continue;
    st.deadline_passed = true;
    if (st.request.improve_after_deadline()) {
      if (st.selector.best()) PublishBest(st, false);  // best so far; later ones are flagged
      continue;
    }
    if (st.selector.best()) PublishBest(st, true);
    Finish(st, msg::DONE_DEADLINE,
           st.selector.best() ? "deadline: best so far published" : "deadline passed with no valid plan");
  }
}

void GatewayService::PublishBest(RequestState& st, bool final_plan) {
  const Candidate& b = *st.selector.best();
  const msg::Job& job = st.jobs.at(b.job_id);
  msg::BestPlan best;
  best.request_id(st.request.request_id());
  best.schema_version(msg::CURRENT_SCHEMA_VERSION);
  best.revision(++st.revision);
  best.job_id(b.job_id);
  best.variant_index(job.variant_index());
  best.worker_id(job.worker_id());
  best.strategy(job.strategy());
  best.backend(job.backend());
  best.status(services::ToSolveStatus(b.plan.status, b.plan.message));
  best.cost(b.plan.cost);
  best.check(services::ToCheckNumbers(b.plan.check));
  best.final_plan(final_plan);
  best.improved_after_deadline(st.deadline_passed && !final_plan && st.revision > 1);
  best.plan_json(cito::PlanToJson(b.plan, -1));
  best.published_unix_ns(services::UnixNanoseconds());
  (void)best_writer_->Write(best);
  Remember(best);
}

void GatewayService::Finish(RequestState& st, msg::DoneReason reason, const std::string& detail) {
  st.done = true;
  st.pending.clear();
  msg::RequestDone d;
  d.request_id(st.request.request_id());
  d.schema_version(msg::CURRENT_SCHEMA_VERSION);
  d.reason(reason);
  d.detail(detail);
  d.best_job_id(st.selector.best() ? st.selector.best()->job_id : "");
  d.jobs_total(static_cast<uint32_t>(st.jobs.size()));
  d.jobs_succeeded(static_cast<uint32_t>(st.selector.valid()));
  d.done_unix_ns(services::UnixNanoseconds());
  (void)done_writer_->Write(d);
  spdlog::info("request {} done: {}", st.request.request_id(), detail);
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
      // request id, job id, flags, cost, then the plan JSON (one line each)
      out << best.request_id() << "\n"
          << best.job_id() << "\n"
          << best.revision() << " " << best.variant_index() << " " << static_cast<int>(best.strategy()) << " "
          << static_cast<int>(best.backend()) << " " << static_cast<int>(best.status()) << " "
          << best.final_plan() << " " << best.improved_after_deadline() << "\n"
          << best.worker_id() << "\n"
          << best.plan_json() << "\n";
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

void GatewayService::RepublishRemembered() {
  namespace fs = std::filesystem;
  if (!fs::exists(config_.state_dir)) return;
  int count = 0;
  for (const auto& e : fs::directory_iterator(config_.state_dir)) {
    if (e.path().extension() != ".bestplan") continue;
    try {
      std::ifstream in(e.path(), std::ios::binary);
      std::string request_id, job_id, flags, worker, plan_json;
      std::getline(in, request_id);
      std::getline(in, job_id);
      std::getline(in, flags);
      std::getline(in, worker);
      std::getline(in, plan_json);
      std::istringstream f(flags);
      unsigned revision, variant;
      int strategy, backend, status, final_plan, after;
      if (!(f >> revision >> variant >> strategy >> backend >> status >> final_plan >> after))
        throw std::runtime_error("corrupt header");
      const cito::Plan plan = cito::PlanFromJson(plan_json);  // refuses a truncated file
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
      best.cost(plan.cost);
      best.check(services::ToCheckNumbers(plan.check));
      best.final_plan(final_plan != 0);
      best.improved_after_deadline(after != 0);
      best.plan_json(plan_json);
      best.published_unix_ns(services::UnixNanoseconds());
      (void)best_writer_->Write(best);
      ++count;
    } catch (const std::exception& ex) {
      spdlog::warn("ignoring remembered best plan {}: {}", e.path().string(), ex.what());
    }
  }
  if (count) spdlog::info("republished {} remembered best plan(s) from {}", count, config_.state_dir.string());
}

}  // namespace footfall::gateway
