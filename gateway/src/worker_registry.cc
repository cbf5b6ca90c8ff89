#include "footfall/gateway/worker_registry.h"

#include <tuple>

namespace footfall::gateway {

void WorkerRegistry::Heartbeat(const std::string& worker, int capacity, Clock::time_point now) {
  Worker& w = workers_[worker];
  w.capacity = std::max(1, capacity);
  w.last_seen = now;
  ++w.heartbeats;
}

std::optional<std::string> WorkerRegistry::PickWorker(const std::set<std::string>& avoid) const {
  std::optional<std::string> pick;
  std::tuple<bool, int, size_t> best{false, 0, 0};
  for (const auto& [id, w] : workers_) {
    const int free = w.capacity - static_cast<int>(w.jobs.size());
    if (free <= 0 || w.heartbeats < 2) continue;
    const std::tuple<bool, int, size_t> key{avoid.count(id) > 0, -free, w.jobs.size()};
    if (!pick || key < best) {
      pick = id;
      best = key;
    }
  }
  return pick;
}

void WorkerRegistry::Assign(const std::string& job, const std::string& worker) {
  workers_.at(worker).jobs.insert(job);
  job_worker_[job] = worker;
}

std::optional<std::string> WorkerRegistry::Complete(const std::string& job) {
  auto it = job_worker_.find(job);
  if (it == job_worker_.end()) return std::nullopt;
  std::string worker = it->second;
  job_worker_.erase(it);
  if (auto w = workers_.find(worker); w != workers_.end()) w->second.jobs.erase(job);
  return worker;
}

std::vector<std::string> WorkerRegistry::Remove(const std::string& worker) {
  std::vector<std::string> orphans;
  auto it = workers_.find(worker);
  if (it == workers_.end()) return orphans;
  for (const auto& job : it->second.jobs) {
    orphans.push_back(job);
    job_worker_.erase(job);
  }
  workers_.erase(it);
  return orphans;
}

std::vector<std::string> WorkerRegistry::ExpireSilent(Clock::time_point now) {
  std::vector<std::string> dead, orphans;
  for (const auto& [id, w] : workers_)
    if (now - w.last_seen > timeout_) dead.push_back(id);
  for (const auto& id : dead)
    for (auto& job : Remove(id)) orphans.push_back(std::move(job));
  return orphans;
}

std::optional<std::string> WorkerRegistry::WorkerOf(const std::string& job) const {
  auto it = job_worker_.find(job);
  if (it == job_worker_.end()) return std::nullopt;
  return it->second;
}

}  // namespace footfall::gateway
