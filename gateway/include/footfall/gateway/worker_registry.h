#pragma once
/// @file worker_registry.h
/// @brief Live planner workers, their load, and the jobs assigned to them.
/// A worker is dead when its heartbeats stop for longer than the timeout or
/// DDS reports its liveliness lost; its jobs go back to the queue.

#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace footfall::gateway {

using Clock = std::chrono::steady_clock;

/// @brief Workers by id, with capacity, load and assigned jobs.
class WorkerRegistry {
 public:
  explicit WorkerRegistry(std::chrono::milliseconds heartbeat_timeout) : timeout_(heartbeat_timeout) {}

  /// Records a heartbeat; a new id registers the worker.
  void Heartbeat(const std::string& worker, int capacity, Clock::time_point now);
  /// The live worker with the most free capacity (ties: fewest jobs, then id); none if all are full.
  /// A worker is offered jobs from its second heartbeat on: discovery can report a match
  /// before the worker's job reader is ready (Fast DDS first-sample gap, docs/topics.md).
  /// Workers in `avoid` (e.g. those that never confirmed this job) are picked only if no other is free.
  std::optional<std::string> PickWorker(const std::set<std::string>& avoid = {}) const;
  void Assign(const std::string& job, const std::string& worker);
  /// The job finished (or was cancelled): frees its slot. Returns the worker it was on, if any.
  std::optional<std::string> Complete(const std::string& job);
  /// Removes workers silent for longer than the timeout; returns their orphaned jobs.
  std::vector<std::string> ExpireSilent(Clock::time_point now);
  /// Removes one worker now (liveliness lost); returns its orphaned jobs.
  std::vector<std::string> Remove(const std::string& worker);

  bool alive(const std::string& worker) const { return workers_.count(worker) > 0; }
  size_t size() const { return workers_.size(); }
  std::optional<std::string> WorkerOf(const std::string& job) const;
  /// How many jobs `worker` holds (0 for an unknown worker).
  size_t JobsOf(const std::string& worker) const {
    auto it = workers_.find(worker);
    return it == workers_.end() ? 0 : it->second.jobs.size();
  }

 private:
  struct Worker {
    int capacity = 1;
    int heartbeats = 0;
    Clock::time_point last_seen;
    std::set<std::string> jobs;
  };
  std::chrono::milliseconds timeout_;
  std::map<std::string, Worker> workers_;
  std::map<std::string, std::string> job_worker_;
};

}  // namespace footfall::gateway
