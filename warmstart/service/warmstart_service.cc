#include "warmstart_service.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "footfall/cito/plan/validation.h"
#include "footfall/cito/transcription/cito_solver.h"
#include "footfall/services/conversions.h"
#include "footfall/services/ids.h"
#include "footfall/services/signals.h"

namespace footfall::warmstart {

namespace {

/// The library file, or an empty library with a warning: a missing or corrupt file must never
/// stop the service (a corrupt one is kept aside as <file>.corrupt for inspection).
TrajectoryLibrary LoadOrEmpty(const std::string& path, const LibraryOptions& options) {
  if (path.empty()) return TrajectoryLibrary(options);
  try {
    TrajectoryLibrary lib = TrajectoryLibrary::Load(path, options);
    if (lib.size() == 0 && !std::filesystem::exists(path))
      spdlog::warn("library {} does not exist yet: starting with an empty library", path);
    else
      spdlog::info("library {}: {} entries", path, lib.size());
    return lib;
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::rename(path, path + ".corrupt", ec);
    spdlog::warn("{}; starting with an empty library{}", e.what(),
                 ec ? "" : " (the bad file is kept as " + path + ".corrupt)");
    return TrajectoryLibrary(options);
  }
}

}  // namespace

WarmStartService::WarmStartService(services::Participant& participant, WarmStartServiceConfig config)
    : participant_(participant), config_(std::move(config)), library_(LoadOrEmpty(config_.library_path, config_.library)) {
  reply_writer_ = services::MakeWriter<msg::WarmStartReply>(participant_);
  query_reader_ = services::MakeReader<msg::WarmStartQuery>(
      participant_, {.on_sample = [this](const msg::WarmStartQuery& q, const auto&) { OnQuery(q); }});
  best_reader_ = services::MakeReader<msg::BestPlan>(
      participant_, {.on_sample = [this](const msg::BestPlan& b, const auto&) { OnBestPlan(b); }});
}

WarmStartService::~WarmStartService() {
  // Readers first: no callback may run into a half-destroyed service.
  query_reader_.reset();
  best_reader_.reset();
  SaveIfDirty();
}

size_t WarmStartService::library_size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return library_.size();
}

void WarmStartService::OnQuery(const msg::WarmStartQuery& q) {
  if (auto bad = services::CheckIds(q)) {  // no reply can be keyed by it
    spdlog::warn("query refused: {}: {}", bad->field, bad->message);
    return;
  }
  msg::WarmStartReply reply;
  reply.request_id(q.request_id());
  reply.schema_version(msg::CURRENT_SCHEMA_VERSION);
  reply.service_id(config_.service_id);
  try {
    if (q.schema_version() != msg::CURRENT_SCHEMA_VERSION)
      throw cito::ProblemError("schema_version", "is " + std::to_string(q.schema_version()) + ", this service reads " +
                                                     std::to_string(msg::CURRENT_SCHEMA_VERSION));
    const cito::ProblemDefinition problem = cito::ParseProblem(q.problem_yaml(), "problem_yaml");
    GeneratorOptions gen = config_.generator;
    if (q.max_candidates() > 0) gen.k = static_cast<int>(std::min<uint32_t>(q.max_candidates(), 16));
    GeneratorResult result;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      problems_[q.request_id()] = q.problem_yaml();
      problem_order_.push_back(q.request_id());
      while (problem_order_.size() > config_.remembered_problems) {
        problems_.erase(problem_order_.front());
        problem_order_.pop_front();
      }
      result = GenerateWarmStarts(library_, problem, gen);
      reply.library_size(static_cast<uint32_t>(library_.size()));
    }
    for (const Candidate& c : result.candidates) {
      msg::WarmStartCandidate m;
      m.kind(c.kind);
      // Library files written before ids were bounded may hold longer ones.
      for (const std::string& source : c.sources) m.source_ids().push_back(services::BoundedId(source));
      m.distances(c.distances);
      m.residual_before(c.projection.residual_before);
      m.residual_after(c.projection.residual_after);
      m.plan_json(cito::PlanToJson(c.plan, -1));
      reply.candidates().push_back(std::move(m));
    }
    reply.message(result.message);
    reply.compute_time_s(result.compute_time_s);
    spdlog::info("query {}: {} candidate(s) in {:.1f} ms{}{}", q.request_id(), result.candidates.size(),
                 1e3 * result.compute_time_s, result.message.empty() ? "" : ": ", result.message);
  } catch (const std::exception& e) {
    reply.message(e.what());
    spdlog::warn("query {}: {}", q.request_id(), e.what());
  }
  reply.replied_unix_ns(services::UnixNanoseconds());
  if (!reply_writer_->WriteFinal(reply)) spdlog::warn("query {}: the reply could not be written", q.request_id());
}

void WarmStartService::OnBestPlan(const msg::BestPlan& b) {
  if (!config_.grow || !b.final_plan()) return;  // only a request's final best plan is kept
  if (auto bad = services::CheckIds(b)) {
    spdlog::warn("best plan refused: {}: {}", bad->field, bad->message);
    return;
  }
  std::string yaml;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = problems_.find(b.request_id());
    if (it == problems_.end()) {
      spdlog::debug("best plan of {}: its problem was never queried here; not added", b.request_id());
      return;
    }
    yaml = it->second;
  }
  try {
    const cito::ProblemDefinition problem = cito::ParseProblem(yaml, "problem of " + b.request_id());
    if (problem.quadruped) {
      spdlog::info("best plan of {}: model quadruped, which the library does not hold; not added", b.request_id());
      return;
    }
    const cito::Plan plan = cito::PlanFromJson(b.plan_json());
    // The library feeds every later solve: re-check the plan rather than trust the gateway.
    const cito::PlanCheck check = cito::CheckPlanOf(problem, plan);
    if (!check.valid) {
      spdlog::warn("best plan of {} fails the independent check: not added to the library", b.request_id());
      return;
    }
    // ... and it must solve the problem this service was asked about (start, goal, horizon, limits,
    // model, a cost no lower than its trajectory's): a forged best plan must not poison the library.
    const cito::TaskCheck task = cito::CheckTaskOf(problem, plan);
    if (!task.ok()) {
      spdlog::warn("best plan of {} does not meet its request ({}): not added to the library", b.request_id(),
                   task.failures.front());
      return;
    }
    if (config_.requires_referee) {
      // Replayed here in MuJoCo, whatever verdict the sample carries: the library feeds every later solve.
      const auto t0 = std::chrono::steady_clock::now();
      const referee::RefereeReport report =
          referee::JudgePlan(problem, plan, b.plan_json(), config_.referee, "best plan of " + b.request_id());
      const double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!report.pass) {
        std::string why;
        for (const std::string& r : report.reasons) why += (why.empty() ? "" : "; ") + r;
        spdlog::warn("best plan of {} fails the referee ({:.0f} ms: {}): not added to the library "
                     "(--library-requires-referee on)",
                     b.request_id(), ms, why);
        return;
      }
      spdlog::info("best plan of {} passes the referee ({:.0f} ms)", b.request_id(), ms);
    }
    LibraryEntry entry = MakeEntry(b.request_id(), yaml, problem, plan);
    std::vector<std::string> evicted;
    std::lock_guard<std::mutex> lock(mutex_);
    const AddOutcome outcome = library_.Add(std::move(entry), &evicted);
    spdlog::info("best plan of {} (cost {:.6g}): {}; library has {} entries{}", b.request_id(), b.cost(),
                 ToString(outcome), library_.size(),
                 evicted.empty() ? "" : fmt::format(" ({} evicted)", evicted.size()));
    if (outcome != AddOutcome::kKeptExisting && outcome != AddOutcome::kRejected && !dirty_) {
      dirty_ = true;
      dirty_since_ = std::chrono::steady_clock::now();
    }
  } catch (const std::exception& e) {
    spdlog::warn("best plan of {}: {}", b.request_id(), e.what());
  }
}

void WarmStartService::SaveIfDirty() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!dirty_ || config_.library_path.empty()) return;
  try {
    library_.Save(config_.library_path);
    dirty_ = false;
    spdlog::info("library saved: {} entries in {}", library_.size(), config_.library_path);
  } catch (const std::exception& e) {
    spdlog::error("{} (the library stays in memory; retrying later)", e.what());
    dirty_since_ = std::chrono::steady_clock::now();
  }
}

void WarmStartService::Run() {
  spdlog::info("warm-start service {} ready: {} entries, k = {}, library requires the referee: {}", config_.service_id,
               library_size(), config_.generator.k, config_.requires_referee ? "on" : "off");
  while (!services::WaitForShutdown(std::chrono::milliseconds(100))) {
    bool due;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      due = dirty_ && std::chrono::steady_clock::now() - dirty_since_ >= config_.save_delay;
    }
    if (due) SaveIfDirty();
  }
  SaveIfDirty();
}

}  // namespace footfall::warmstart
