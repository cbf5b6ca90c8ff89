#pragma once
/// @file recorder.h
/// @brief footfall-record's library: subscribes to Footfall's topics on a domain and writes every
///        sample, as the bytes received, to MCAP (docs/logs.md).
///
/// One reader per selected topic (raw_topic.h: the payload as on the wire), with the topic table's
/// reliability and durability (so it matches the writers the table describes, and gets the history
/// of TRANSIENT_LOCAL writers on match) and a deep history (256 per instance) so a slow moment of the
/// recorder loses nothing. Writers are discovered as they appear (the participant's discovery
/// listener): the first writer of a topic gives its channel's QoS metadata. Listener threads only
/// queue the sample; one writer thread writes the file (chunks, split files, chunks closed after
/// `chunk_interval_s` so a kill -9 loses at most that much).
///
/// A channel per topic: schema "footfall::msg::<Type>" (encoding "omgidl": the definitions of
/// idl/footfall.idl that the type needs, omgidl.h IdlTextFor), message encoding "cdr", log time = reception time, publish time = the writer's
/// source timestamp (ns since the Unix epoch), metadata: the topic's DDS type, the discovered writer's
/// reliability, durability, liveliness (kind and lease), ownership, and the topic table's history
/// depth (not carried by discovery).

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "footfall/logs/mcap.h"
#include "footfall/logs/raw_topic.h"
#include "footfall/services/participant.h"

namespace footfall::logs {

/// @brief Which topics pass `--topics` / `--exclude` (regular expressions, ECMAScript, searched in
/// the topic name): a topic is kept if it matches any of `topics` (or `topics` is empty) and none of
/// `exclude`.
struct TopicFilter {
  std::vector<std::string> topics, exclude;
  /// @throws std::invalid_argument naming the expression if one does not compile.
  void Check() const;
  bool Keeps(const std::string& topic) const;
};

/// @brief What footfall-record is asked to do.
struct RecorderOptions {
  std::string out;          ///< run.mcap; with splitting run_0.mcap, run_1.mcap, ...
  TopicFilter filter;
  std::string compression;  ///< "" or "zstd"
  uint64_t split_size = 0;  ///< bytes per file; 0: no split by size
  double split_duration_s = 0;  ///< seconds of messages per file; 0: no split by duration
  uint64_t chunk_size = 1 << 20;
  double chunk_interval_s = 1.0;  ///< an open chunk older than this is written out
};

/// @brief Counts of a recording so far.
struct RecorderStats {
  uint64_t messages = 0;
  uint64_t payload_bytes = 0;
  std::vector<std::string> files;
  std::map<std::string, uint64_t> per_topic;
};

/// @brief Records Footfall's topics of `participant`'s domain until Stop().
class Recorder {
 public:
  /// @throws std::runtime_error if no topic passes the filter, the file cannot be created or Fast DDS
  ///         refuses a reader.
  Recorder(services::Participant& participant, RecorderOptions options);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Stops the readers, writes what is queued and closes the file (summary, indexes). Idempotent.
  /// @throws McapError if the file cannot be finished.
  void Stop();
  RecorderStats stats() const;
  /// The topics being recorded.
  std::vector<std::string> topics() const;
  /// The output file name of split `index` ("run.mcap" without splitting).
  static std::string FileName(const RecorderOptions& options, int index);

  struct Queued {
    size_t topic;  ///< index into FootfallTopics()
    uint64_t log_time, publish_time;
    std::string bytes;
  };
  class Listeners;  ///< (recorder.cc) the reader and participant listeners

 private:
  void CreateReaders();
  void WriterLoop();
  void Write(const Queued& q);
  void OpenFile();

  services::Participant& participant_;
  RecorderOptions options_;
  std::unique_ptr<Listeners> listeners_;
  mutable std::mutex mutex_;  ///< queue_, stats_, qos_, stopping_
  std::condition_variable queued_;
  std::deque<Queued> queue_;
  bool stopping_ = false;
  RecorderStats stats_;
  std::map<std::string, std::map<std::string, std::string>> qos_;  ///< topic -> discovered writer QoS
  std::thread writer_thread_;
  // Writer thread only:
  std::unique_ptr<McapWriter> file_;
  int file_index_ = 0;
  uint64_t file_first_time_ = 0;
  std::map<std::string, uint16_t> schemas_;  ///< type name -> schema of the open file
  std::map<size_t, uint16_t> channels_;  ///< topic index -> channel of the open file
  bool stopped_ = false;
  std::exception_ptr writer_error_;
};

}  // namespace footfall::logs
