#pragma once
/// @file warmstart_service.h
/// @brief footfall-warmstart: the design card's warm-start generator as a DDS
/// process. Answers each WarmStartQuery with up to k adapted candidates from
/// the trajectory library (within a time budget), grows the library from the
/// gateway's final best plans (re-checked with the core's independent
/// validation and, by default, re-judged by the MuJoCo referee: only plans that
/// pass are added), and persists it crash-safely (trajectory_library.h).

#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "footfall/referee/referee.h"
#include "footfall/services/topics.h"
#include "footfall/warmstart/trajectory_library.h"
#include "footfall/warmstart/warm_start_generator.h"

namespace footfall::warmstart {

struct WarmStartServiceConfig {
  std::string service_id;
  std::string library_path;            ///< empty: in memory only
  LibraryOptions library;
  GeneratorOptions generator;
  bool grow = true;                    ///< add final best plans to the library
  /// Add only plans that pass the referee, run here on the service's own parse of the problem
  /// (the verdict the BestPlan carries is the gateway's word, not trusted).
  bool requires_referee = true;
  referee::RefereeOptions referee;     ///< thresholds (footfall-verify's defaults)
  std::chrono::milliseconds save_delay{500};  ///< coalesce saves of a burst of additions
  size_t remembered_problems = 1000;   ///< problem texts kept to match best plans to their queries
};

class WarmStartService {
 public:
  WarmStartService(services::Participant& participant, WarmStartServiceConfig config);
  ~WarmStartService();
  /// Serves until shutdown is requested; saves the library before returning.
  void Run();
  size_t library_size() const;

 private:
  void OnQuery(const msg::WarmStartQuery& q);
  void OnBestPlan(const msg::BestPlan& b);
  void SaveIfDirty();

  services::Participant& participant_;
  WarmStartServiceConfig config_;
  mutable std::mutex mutex_;  // library_, problems_, dirty_
  TrajectoryLibrary library_;
  std::map<std::string, std::string> problems_;  // request_id -> problem_yaml
  std::deque<std::string> problem_order_;
  bool dirty_ = false;
  std::chrono::steady_clock::time_point dirty_since_;

  std::unique_ptr<services::Writer<msg::WarmStartReply>> reply_writer_;
  std::unique_ptr<services::Reader<msg::WarmStartQuery>> query_reader_;
  std::unique_ptr<services::Reader<msg::BestPlan>> best_reader_;
};

}  // namespace footfall::warmstart
