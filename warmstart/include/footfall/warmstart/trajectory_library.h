#pragma once
/// @file trajectory_library.h
/// @brief The trajectory library of the warm-start generator: solved plans
/// indexed by problem features, searched by k nearest neighbours (a nanoflann
/// kd-tree per problem signature). Lembono et al. 2020 ("Memory of motion")
/// and chapter 59.8.2: retrieve the solutions of the most similar solved
/// problems and start from them.
///
/// Growth rules: an entry closer than `merge_distance` to an existing entry of
/// the same signature is a near-duplicate — only the cheaper of the two is kept;
/// beyond `max_entries` the least recently used entry (created or returned by a
/// query) is evicted.
///
/// Persistence: one file, written whole to "<file>.tmp", fsync'ed and renamed
/// over the old one (a crash leaves either the old or the new library, never a
/// torn one); its first line carries a format tag, the entry count and an
/// FNV-1a 64 checksum of the rest, so a corrupt or truncated file is detected.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "footfall/cito/plan/plan.h"

namespace footfall::warmstart {

/// @brief One solved problem.
struct LibraryEntry {
  std::string id;              ///< unique, e.g. "e17" or the request id it came from
  std::string model;           ///< cito model name
  std::string signature;       ///< ProblemSignature of its problem
  Eigen::VectorXd features;    ///< ProblemFeatures of its problem
  std::string problem_yaml;    ///< the problem it solves (adaptation needs its terrain and boundary)
  cito::Plan plan;             ///< the solved trajectory
  double cost = 0.0;
  std::string strategy;
  double solve_time_s = 0.0;
  int iterations = 0;
  uint64_t created_unix_ns = 0;
  uint64_t last_used_unix_ns = 0;  ///< last time a query returned it (or created)
  uint64_t uses = 0;               ///< times a query returned it
};

/// @brief A neighbour found by a query.
struct Neighbour {
  const LibraryEntry* entry = nullptr;
  double distance = 0.0;  ///< Euclidean, in scaled feature units
};

struct LibraryOptions {
  size_t max_entries = 2000;      ///< size bound; LRU eviction beyond it
  double merge_distance = 0.05;   ///< near-duplicate radius (scaled units)
  double horizon_ratio = 2.0;     ///< compatible horizon: T_entry / T_query within [1/r, r]
};

/// What Add() did with a new entry.
enum class AddOutcome { kAdded, kReplacedDuplicate, kKeptExisting, kRejected };
std::string ToString(AddOutcome outcome);

/// Error reading a library file; the message names the file.
class LibraryFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The checksum a library file's header line carries for its body (everything after the header
/// line, without the final newline), as hex: "<tag> <version> <entries> <checksum>".
uint64_t LibraryChecksum(const std::string& body);

class TrajectoryLibrary {
 public:
  explicit TrajectoryLibrary(LibraryOptions options = {});
  ~TrajectoryLibrary();
  TrajectoryLibrary(TrajectoryLibrary&&) noexcept;
  TrajectoryLibrary& operator=(TrajectoryLibrary&&) noexcept;

  const LibraryOptions& options() const { return options_; }
  size_t size() const { return entries_.size(); }
  const std::vector<std::unique_ptr<LibraryEntry>>& entries() const { return entries_; }

  /// Adds an entry (merging a near-duplicate, evicting beyond the size bound).
  /// The features must be finite and of the signature's dimension; if not: kRejected.
  /// `evicted` (optional) receives the ids removed by the size bound.
  AddOutcome Add(LibraryEntry entry, std::vector<std::string>* evicted = nullptr);

  /// The k nearest entries of `signature` with a compatible horizon, nearest first (kd-tree).
  std::vector<Neighbour> Nearest(const std::string& signature, const Eigen::VectorXd& features,
                                 double horizon_s, int k) const;
  /// The same by exhaustive search (the test oracle for the kd-tree).
  std::vector<Neighbour> NearestBruteForce(const std::string& signature, const Eigen::VectorXd& features,
                                           double horizon_s, int k) const;
  /// Marks entries as returned by a query (for LRU eviction).
  void MarkUsed(const std::vector<Neighbour>& neighbours, uint64_t now_unix_ns);

  /// Writes the library crash-safely (see the file comment). Throws std::runtime_error naming the file.
  void Save(const std::string& path) const;
  /// Reads a library. A missing file is an empty library; a corrupt one throws LibraryFileError
  /// (callers that must not fail catch it, warn, and start empty).
  static TrajectoryLibrary Load(const std::string& path, LibraryOptions options = {});
  /// The same from a file's contents (header line, then the JSON body); `path` names it in errors.
  static TrajectoryLibrary Parse(const std::string& contents, const std::string& path, LibraryOptions options = {});

 private:
  /// Every entry read from a file is checked before it is used (issue 13: a crafted file with a
  /// valid checksum and an entry without features crashed every query): ids present and unique,
  /// features present, finite and of one size per signature, cost finite, a trajectory for the
  /// entry's model that fits its own problem (which must parse). @throws LibraryFileError
  /// "entry <i> ('<id>'): <field>: <why>".
  static void CheckEntry(const LibraryEntry& e, size_t index, const std::vector<std::unique_ptr<LibraryEntry>>& before);
  struct Index;  // kd-trees per signature, rebuilt lazily after changes
  void Invalidate();
  const Index& index() const;

  LibraryOptions options_;
  std::vector<std::unique_ptr<LibraryEntry>> entries_;
  mutable std::unique_ptr<Index> index_;
  uint64_t next_id_ = 1;
};

/// Seconds since the epoch in nanoseconds (entry stamps).
uint64_t NowUnixNs();

}  // namespace footfall::warmstart
