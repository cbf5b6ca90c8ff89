// footfall-planner: a planner worker. One solve at a time (scale by running
// more processes). Announces itself with heartbeats, takes the jobs assigned
// to it, solves them with the CITO core, publishes throttled progress and the
// result; cancels a job when its request is done; on SIGTERM ends the running
// job with status "cancelled" and leaves cleanly.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <condition_variable>
#include <algorithm>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "footfall/services/conversions.h"
#include "footfall/services/ids.h"
#include "footfall/services/logging.h"
#include "footfall/services/options.h"
#include "footfall/services/signals.h"
#include "footfall/services/topics.h"
#include "job_runner.h"

using namespace footfall;
using namespace std::chrono_literals;

namespace {

/// The participant that wrote a sample (its writer's GUID prefix): a job's gateway.
using Writer = eprosima::fastrtps::rtps::GuidPrefix_t;

/// A job and the gateway (participant) that assigned it: only that gateway's RequestDone or
/// reassignment cancels it (anyone can write a RequestDone, issue 13).
struct QueuedJob {
  msg::Job job;
  Writer gateway;
};

/// Jobs assigned to this worker, in arrival order; cancelled requests drop out.
class JobQueue {
 public:
  /// Queues `job`; a newer attempt of a job already queued from the same gateway replaces it in
  /// place (the gateway requeued it to this worker: one solve answers both, any attempt counts).
  void Push(msg::Job job, const Writer& gateway) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto same = std::find_if(jobs_.begin(), jobs_.end(), [&](const QueuedJob& j) {
        return j.job.job_id() == job.job_id() && j.gateway == gateway;
      });
      if (same != jobs_.end())
        same->job = std::move(job);
      else
        jobs_.push_back({std::move(job), gateway});
    }
    cv_.notify_one();
  }
  std::optional<QueuedJob> Pop(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [&] { return !jobs_.empty(); })) return std::nullopt;
    QueuedJob j = std::move(jobs_.front());
    jobs_.pop_front();
    return j;
  }
  /// Drops the queued jobs of `request_id` that `gateway` assigned.
  void DropRequest(const std::string& request_id, const Writer& gateway) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::erase_if(jobs_, [&](const QueuedJob& j) { return j.job.request_id() == request_id && j.gateway == gateway; });
  }
  /// Drops queued copies of `job_id` that `gateway` assigned (it gave the job to another worker).
  void DropJob(const std::string& job_id, const Writer& gateway) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::erase_if(jobs_, [&](const QueuedJob& j) { return j.job.job_id() == job_id && j.gateway == gateway; });
  }
  size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return jobs_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<QueuedJob> jobs_;
};

std::string HostName() {
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  return host;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"footfall-planner: solves CITO jobs assigned by the gateway"};
  services::CommonOptions common;
  services::AddCommonOptions(app, common);
  const std::string host = HostName();
  std::string worker_id = services::DerivedId(host, "-" + std::to_string(getpid()));  // within footfall.idl's Id
  double heartbeat_s = 0.5;
  app.add_option("--id", worker_id, "worker id (default host-pid)");
  app.add_option("--heartbeat", heartbeat_s, "seconds between status samples")->check(CLI::Range(0.05, 10.0));
  CLI11_PARSE(app, argc, argv);
  if (auto bad = services::CheckIds({{"--id", worker_id}})) {
    std::fprintf(stderr, "footfall-planner: error: %s %s\n", bad->field.c_str(), bad->message.c_str());
    return 2;
  }
  if (!services::StartProcess("footfall-planner", common)) return 2;

  try {
    services::Participant participant(common.ToParticipantOptions("footfall-planner " + worker_id, services::Role::kPlanner));
    auto status_writer = services::MakeWriter<msg::WorkerStatus>(participant);
    auto progress_writer = services::MakeWriter<msg::JobProgress>(participant);
    auto result_writer = services::MakeWriter<msg::JobResult>(participant);

    JobQueue queue;
    std::mutex current_mutex;
    std::string current_job, current_request;
    Writer current_gateway;  // (current_mutex) the participant that assigned the running job
    std::atomic<bool> cancel{false};
    std::atomic<unsigned long long> solved{0}, failed{0};

    auto job_reader = services::MakeReader<msg::Job>(
        participant, {.on_sample = [&](const msg::Job& job, const auto& info) {
          const Writer from = info.sample_identity.writer_guid().guidPrefix;
          if (auto bad = services::CheckIds(job)) {  // never a job of the gateway's: nothing to answer it under
            spdlog::error("job refused: {}: {}", bad->field, bad->message);
            return;
          }
          if (job.worker_id() != worker_id) {
            // Assigned to another worker; if it was ours before (the gateway requeued it: we never
            // confirmed it in time), our copy is stale: its result would be ignored.
            queue.DropJob(job.job_id(), from);
            std::lock_guard<std::mutex> lock(current_mutex);
            if (current_job == job.job_id() && current_gateway == from) {
              spdlog::info("job {} was reassigned to {}: cancelling it here", job.job_id(), job.worker_id());
              cancel = true;
            }
            return;
          }
          {
            // Requeued to us while we run it (we confirmed too late): the running solve answers it.
            std::lock_guard<std::mutex> lock(current_mutex);
            if (current_job == job.job_id() && current_gateway == from) return;
          }
          services::TracePoint("wk_job_rx", job.job_id());
          queue.Push(job, from);  // first: the job loop wakes while this thread logs
          spdlog::info("job {} ({} / {}) received", job.job_id(), services::FromStrategy(job.strategy()),
                       services::FromBackend(job.backend()));
        },
                     // Only enqueues: on Fast DDS's listener thread, one thread hand-off less per job.
                     .on_listener_thread = true});
    auto done_reader = services::MakeReader<msg::RequestDone>(
        participant, {.on_sample = [&](const msg::RequestDone& done, const auto& info) {
          if (services::CheckIds(done)) return;  // no job of ours has such a request id
          const Writer from = info.sample_identity.writer_guid().guidPrefix;
          queue.DropRequest(done.request_id(), from);
          std::lock_guard<std::mutex> lock(current_mutex);
          if (current_request == done.request_id() && current_gateway == from) {
            spdlog::info("request {} is done: cancelling job {}", done.request_id(), current_job);
            cancel = true;
          }
        },
                     .on_listener_thread = true});

    const auto started = services::UnixNanoseconds();
    unsigned long long seq = 0;
    auto publish_status = [&](msg::WorkerState state) {
      msg::WorkerStatus s;
      s.worker_id(worker_id);
      s.schema_version(msg::CURRENT_SCHEMA_VERSION);
      s.state(state);
      s.capacity(1);
      {
        std::lock_guard<std::mutex> lock(current_mutex);
        s.busy(current_job.empty() ? 0 : 1);
        s.current_job_id(current_job);
      }
      s.backends({msg::BACKEND_IPOPT, msg::BACKEND_NLOPT});
      s.solved_count(solved);
      s.failed_count(failed);
      s.heartbeat_seq(++seq);
      s.host(host);
      s.pid(static_cast<uint32_t>(getpid()));
      s.started_unix_ns(started);
      (void)status_writer->Write(s);
    };
    // The heartbeat thread publishes every heartbeat_s, and when poked: a job started (the gateway's
    // start confirmation: current_job_id). It confirms kStartConfirmDelay after the start, and only if
    // the job is still running: a shorter job's result confirms it (the gateway takes a result as
    // the start confirmation too), so a short job costs no status write and no status handling in
    // the gateway while it runs. Poking keeps the DDS write off the job loop. (No poke when a job
    // ends: the result says it, and the gateway should verify it undisturbed.)
    constexpr auto kStartConfirmDelay = 50ms;  // far below the gateway's --start-timeout (3 s)
    std::mutex heartbeat_mutex;
    std::condition_variable heartbeat_cv;
    bool stop_heartbeat = false;
    std::string poked_job;  // under heartbeat_mutex: a job that started, not yet scheduled for confirmation
    // Progress instances of finished jobs (best effort, nothing to repair): the heartbeat thread
    // unregisters them, so that the writer drops its copies, off the job loop (an unregister right
    // after the result is a DDS write to every progress reader while the gateway takes the result).
    std::vector<msg::JobProgress> finished_progress;  // under heartbeat_mutex
    auto unregister_finished_progress = [&] {  // without heartbeat_mutex held
      std::vector<msg::JobProgress> done;
      {
        std::lock_guard<std::mutex> lock(heartbeat_mutex);
        done.swap(finished_progress);
      }
      for (const auto& key : done) (void)progress_writer->Unregister(key);
    };
    auto poke_heartbeat = [&](const std::string& job_id) {
      {
        std::lock_guard<std::mutex> lock(heartbeat_mutex);
        poked_job = job_id;
      }
      heartbeat_cv.notify_one();
    };
    std::thread heartbeat([&] {
      using Clock = std::chrono::steady_clock;
      const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(heartbeat_s));
      std::unique_lock<std::mutex> hb_lock(heartbeat_mutex);
      Clock::time_point next_beat = Clock::now();  // the first status at once
      std::optional<std::pair<std::string, Clock::time_point>> confirm;  // (job, when)
      while (!stop_heartbeat) {
        if (!poked_job.empty()) confirm.emplace(std::exchange(poked_job, {}), Clock::now() + kStartConfirmDelay);
        const auto now = Clock::now();
        const bool beat = now >= next_beat, confirm_due = confirm && now >= confirm->second;
        if (!beat && !confirm_due) {
          heartbeat_cv.wait_until(hb_lock, confirm ? std::min(next_beat, confirm->second) : next_beat,
                                  [&] { return !poked_job.empty() || stop_heartbeat; });
          continue;
        }
        const std::string to_confirm = confirm_due ? confirm->first : std::string();
        if (confirm_due) confirm.reset();
        hb_lock.unlock();
        std::string busy;
        {
          std::lock_guard<std::mutex> lock(current_mutex);
          busy = current_job;
        }
        if (beat || busy == to_confirm) {  // a confirmation only while its job still runs
          publish_status(services::ShutdownRequested() ? msg::WORKER_DRAINING
                                                       : (busy.empty() ? msg::WORKER_IDLE : msg::WORKER_BUSY));
          next_beat = now + period;
        }
        if (beat) unregister_finished_progress();
        hb_lock.lock();
      }
    });
    // Cancellation on shutdown: one watcher for the process's life (a per-job thread polling every
    // 20 ms cost up to 20 ms per job in its join).
    std::atomic<bool> stop_watcher{false};
    std::thread watcher([&] {
      while (!stop_watcher)
        if (services::WaitForShutdown(200ms)) {
          cancel = true;
          return;
        }
    });
    spdlog::info("worker {} ready on domain {}", worker_id, common.domain);

    while (!services::ShutdownRequested()) {
      auto queued = queue.Pop(100ms);
      if (!queued) continue;
      msg::Job* job = &queued->job;
      {
        std::lock_guard<std::mutex> lock(current_mutex);
        current_job = job->job_id();
        current_request = job->request_id();
        current_gateway = queued->gateway;
        cancel = services::ShutdownRequested();
      }
      // The start confirmation: the gateway requeues a job that no WorkerStatus shows taken in time.
      poke_heartbeat(job->job_id());
      planner::JobSpec spec{job->job_id(),
                            job->problem_yaml(),
                            services::FromStrategy(job->strategy()),
                            services::FromBackend(job->backend()),
                            job->warm_start_json(),
                            job->seed()};
      services::TracePoint("wk_job_start", job->job_id());
      const auto t0 = std::chrono::steady_clock::now();
      bool progress_written = false;
      msg::JobProgress p;  // the job's fields once; each update only its numbers
      p.job_id(job->job_id());
      p.schema_version(msg::CURRENT_SCHEMA_VERSION);
      p.request_id(job->request_id());
      p.worker_id(worker_id);
      // Cancellation (`cancel`): the request finished, the job was reassigned, or shutdown.
      const cito::Plan plan = planner::RunJob(spec, cancel, [&](const planner::JobProgressUpdate& u) {
        p.stage(u.stage);
        p.parameter(u.parameter);
        p.total_iterations(u.iterations);
        p.objective(u.objective);
        p.constraint_violation(u.constraint_violation);
        p.complementarity(u.complementarity);
        p.elapsed_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        progress_written = progress_writer->Write(p) || progress_written;
      });
      services::TracePoint("wk_solve_end", job->job_id());

      msg::JobResult r;
      r.job_id(job->job_id());
      r.schema_version(msg::CURRENT_SCHEMA_VERSION);
      r.request_id(job->request_id());
      r.variant_index(job->variant_index());
      r.worker_id(worker_id);
      r.attempt(job->attempt());
      r.strategy(job->strategy());
      r.backend(job->backend());
      r.seed(job->seed());
      r.status(services::ToSolveStatus(plan.status, plan.message));
      r.message(plan.message);
      r.cost(plan.cost);
      r.iterations(static_cast<uint32_t>(plan.iterations));
      r.solve_time_s(plan.solve_time_s);
      r.check(services::ToCheckNumbers(plan.check));
      if (!plan.trajectory.empty()) r.plan_json(cito::PlanToJson(plan, -1));
      r.finished_unix_ns(services::UnixNanoseconds());
      // Written once per (job, attempt): unregistered once acknowledged, so the writer does not keep
      // every result's copy for its whole life (docs/topics.md, Instance lifecycle).
      services::TracePoint("wk_result_write", job->job_id());
      (void)result_writer->WriteFinal(r);
      services::TracePoint("wk_result_written", job->job_id());
      if (progress_written) {
        std::lock_guard<std::mutex> lock(heartbeat_mutex);
        finished_progress.push_back(p);  // no poke: unregistered at the next heartbeat
      }
      (plan.check.valid ? solved : failed)++;
      {
        std::lock_guard<std::mutex> lock(current_mutex);
        current_job.clear();
        current_request.clear();
      }
      spdlog::info("job {}: {} cost {:.6g}, {} iterations, {:.3f} s", job->job_id(),
                   services::FromSolveStatus(r.status()), plan.cost, plan.iterations, plan.solve_time_s);
    }
    stop_watcher = true;
    watcher.join();
    {
      std::lock_guard<std::mutex> lock(heartbeat_mutex);
      stop_heartbeat = true;
    }
    heartbeat_cv.notify_one();
    heartbeat.join();
    unregister_finished_progress();
    publish_status(msg::WORKER_STOPPED);
    (void)result_writer->WaitForAcknowledgments(2s);
    (void)status_writer->WaitForAcknowledgments(1s);
    spdlog::info("worker {} stopped (signal {})", worker_id, services::ShutdownSignal());
  } catch (const std::exception& e) {
    spdlog::critical("footfall-planner: {}", e.what());
    return 1;
  }
  return 0;
}
