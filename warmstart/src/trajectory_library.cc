#include "footfall/warmstart/trajectory_library.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nanoflann.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

#include "footfall/cito/text.h"
#include "footfall/cito/transcription/cito_solver.h"

namespace footfall::warmstart {

namespace {

constexpr const char* kFormatTag = "footfall-trajectory-library";
constexpr int kFormatVersion = 1;

// The file's checksum (LibraryChecksum). Not cito::Fnv1a64: its offset basis lost the standard
// one's last digit (14695981039346656037) long ago, and the files written since carry this one.
uint64_t Fnv1a64(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

bool HorizonCompatible(double a, double b, double ratio) {
  if (!(a > 0) || !(b > 0)) return false;
  const double r = a / b;
  return r <= ratio && r >= 1.0 / ratio;
}

double EntryHorizon(const LibraryEntry& e) {
  return e.plan.trajectory.empty() ? 0.0 : e.plan.trajectory.back().t - e.plan.trajectory.front().t;
}

}  // namespace

uint64_t NowUnixNs() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

std::string ToString(AddOutcome o) {
  switch (o) {
    case AddOutcome::kAdded: return "added";
    case AddOutcome::kReplacedDuplicate: return "replaced a near-duplicate";
    case AddOutcome::kKeptExisting: return "kept the cheaper near-duplicate already stored";
    case AddOutcome::kRejected: return "rejected";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// kd-tree per signature (nanoflann). The dataset adaptor reads the entries' feature vectors in place.

struct TrajectoryLibrary::Index {
  struct Points {
    std::vector<const LibraryEntry*> entries;
    size_t kdtree_get_point_count() const { return entries.size(); }
    double kdtree_get_pt(size_t i, size_t d) const { return entries[i]->features[static_cast<Eigen::Index>(d)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const { return false; }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Points>, Points, -1, uint32_t>;
  struct Family {
    Points points;
    std::unique_ptr<Tree> tree;
  };
  std::map<std::string, Family> families;
};

TrajectoryLibrary::TrajectoryLibrary(LibraryOptions options) : options_(options) {}
TrajectoryLibrary::~TrajectoryLibrary() = default;
TrajectoryLibrary::TrajectoryLibrary(TrajectoryLibrary&&) noexcept = default;
TrajectoryLibrary& TrajectoryLibrary::operator=(TrajectoryLibrary&&) noexcept = default;

void TrajectoryLibrary::Invalidate() { index_.reset(); }

const TrajectoryLibrary::Index& TrajectoryLibrary::index() const {
  if (index_) return *index_;
  auto idx = std::make_unique<Index>();
  for (const auto& e : entries_) idx->families[e->signature].points.entries.push_back(e.get());
  for (auto& [sig, fam] : idx->families) {
    const auto dim = static_cast<size_t>(fam.points.entries.front()->features.size());
    fam.tree = std::make_unique<Index::Tree>(dim, fam.points, nanoflann::KDTreeSingleIndexAdaptorParams(8));
  }
  index_ = std::move(idx);
  return *index_;
}

std::vector<Neighbour> TrajectoryLibrary::Nearest(const std::string& signature, const Eigen::VectorXd& features,
                                                  double horizon_s, int k) const {
  std::vector<Neighbour> out;
  if (k <= 0) return out;
  const Index& idx = index();
  auto it = idx.families.find(signature);
  if (it == idx.families.end()) return out;
  const Index::Family& fam = it->second;
  const size_t n = fam.points.entries.size();
  if (static_cast<Eigen::Index>(fam.points.entries.front()->features.size()) != features.size()) return out;
  // Ask for more than k and drop incompatible horizons; widen until k are found or all were seen.
  for (size_t want = std::min(n, static_cast<size_t>(2 * k)); ; want = std::min(n, 4 * want)) {
    std::vector<uint32_t> ids(want);
    std::vector<double> d2(want);
    const size_t got = fam.tree->knnSearch(features.data(), want, ids.data(), d2.data());
    out.clear();
    for (size_t i = 0; i < got && static_cast<int>(out.size()) < k; ++i) {
      const LibraryEntry* e = fam.points.entries[ids[i]];
      if (HorizonCompatible(EntryHorizon(*e), horizon_s, options_.horizon_ratio))
        out.push_back({e, std::sqrt(d2[i])});
    }
    if (static_cast<int>(out.size()) >= k || want >= n) break;
  }
  return out;
}

std::vector<Neighbour> TrajectoryLibrary::NearestBruteForce(const std::string& signature,
                                                            const Eigen::VectorXd& features, double horizon_s,
                                                            int k) const {
  std::vector<Neighbour> all;
  for (const auto& e : entries_)
    if (e->signature == signature && e->features.size() == features.size() &&
        HorizonCompatible(EntryHorizon(*e), horizon_s, options_.horizon_ratio))
      all.push_back({e.get(), (e->features - features).norm()});
  std::stable_sort(all.begin(), all.end(), [](const Neighbour& a, const Neighbour& b) { return a.distance < b.distance; });
  if (static_cast<int>(all.size()) > k) all.resize(std::max(k, 0));
  return all;
}

void TrajectoryLibrary::MarkUsed(const std::vector<Neighbour>& neighbours, uint64_t now) {
  for (const auto& n : neighbours)
    for (auto& e : entries_)
      if (e.get() == n.entry) {
        e->last_used_unix_ns = now;
        ++e->uses;
      }
}

AddOutcome TrajectoryLibrary::Add(LibraryEntry entry, std::vector<std::string>* evicted) {
  if (entry.features.size() == 0 || !entry.features.allFinite() || entry.plan.trajectory.empty() ||
      !std::isfinite(entry.cost))
    return AddOutcome::kRejected;
  for (const auto& e : entries_)
    if (e->signature == entry.signature && e->features.size() != entry.features.size()) return AddOutcome::kRejected;
  if (entry.id.empty()) entry.id = std::string("e").append(std::to_string(next_id_));  // not "e" + s: GCC 12 -Wrestrict false positive
  ++next_id_;
  if (entry.created_unix_ns == 0) entry.created_unix_ns = NowUnixNs();
  if (entry.last_used_unix_ns == 0) entry.last_used_unix_ns = entry.created_unix_ns;

  // Near-duplicate (same id, or same signature within merge_distance): keep the cheaper plan.
  LibraryEntry* twin = nullptr;
  double best = options_.merge_distance;
  for (auto& e : entries_) {
    if (e->signature != entry.signature) continue;
    const double d = (e->features - entry.features).norm();
    if (e->id == entry.id || d < best) {
      twin = e.get();
      if (e->id == entry.id) break;
      best = d;
    }
  }
  Invalidate();
  if (twin) {
    if (entry.cost >= twin->cost) return AddOutcome::kKeptExisting;
    entry.uses = twin->uses;
    *twin = std::move(entry);
    return AddOutcome::kReplacedDuplicate;
  }
  entries_.push_back(std::make_unique<LibraryEntry>(std::move(entry)));
  // Size bound: evict the least recently used, never the entry just added.
  while (entries_.size() > std::max<size_t>(options_.max_entries, 1)) {
    auto lru = std::min_element(entries_.begin(), entries_.end() - 1, [](const auto& a, const auto& b) {
      return a->last_used_unix_ns < b->last_used_unix_ns;
    });
    if (evicted) evicted->push_back((*lru)->id);
    entries_.erase(lru);
  }
  return AddOutcome::kAdded;
}

// ---------------------------------------------------------------------------------------------
// Persistence

void TrajectoryLibrary::Save(const std::string& path) const {
  nlohmann::json body;
  body["next_id"] = next_id_;
  body["entries"] = nlohmann::json::array();
  for (const auto& e : entries_) {
    nlohmann::json j;
    j["id"] = e->id;
    j["model"] = e->model;
    j["signature"] = e->signature;
    j["features"] = std::vector<double>(e->features.data(), e->features.data() + e->features.size());
    j["problem_yaml"] = e->problem_yaml;
    j["plan"] = nlohmann::json::parse(cito::PlanToJson(e->plan, -1));
    j["cost"] = e->cost;
    j["strategy"] = e->strategy;
    j["solve_time_s"] = e->solve_time_s;
    j["iterations"] = e->iterations;
    j["created_unix_ns"] = e->created_unix_ns;
    j["last_used_unix_ns"] = e->last_used_unix_ns;
    j["uses"] = e->uses;
    body["entries"].push_back(std::move(j));
  }
  const std::string text = body.dump();
  char header[160];
  std::snprintf(header, sizeof header, "%s %d %zu %016llx\n", kFormatTag, kFormatVersion, entries_.size(),
                static_cast<unsigned long long>(Fnv1a64(text)));
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(tmp + ": cannot write: " + std::strerror(errno));
  std::string all;
  all.reserve(std::strlen(header) + text.size() + 1);
  all.append(header).append(text).push_back('\n');
  size_t done = 0;
  while (done < all.size()) {
    const ssize_t w = ::write(fd, all.data() + done, all.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw std::runtime_error(tmp + ": write failed: " + why);
    }
    done += static_cast<size_t>(w);
  }
  // fsync before rename: after a crash the name points at either the old or the complete new file.
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw std::runtime_error(tmp + ": fsync failed: " + std::strerror(errno));
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": rename failed: " + std::strerror(errno));
}

void TrajectoryLibrary::CheckEntry(const LibraryEntry& e, size_t index,
                                   const std::vector<std::unique_ptr<LibraryEntry>>& before) {
  const std::string where = "entry " + std::to_string(index) + " ('" + cito::Excerpt(e.id, 64) + "'): ";
  auto bad = [&](const std::string& field, const std::string& why) { throw LibraryFileError(where + field + ": " + why); };
  if (e.id.empty()) bad("id", "empty");
  if (e.model.empty()) bad("model", "empty");
  if (e.signature.empty()) bad("signature", "empty");
  // A query's k-d tree takes its dimension from the entries: an empty or NaN feature vector
  // crashed footfall-library stats/query and footfall-warmstart (issue 13).
  if (e.features.size() == 0) bad("features", "empty");
  if (!e.features.allFinite()) bad("features", "not all finite");
  if (!std::isfinite(e.cost)) bad("cost", "not finite");
  if (e.plan.trajectory.empty()) bad("plan", "no trajectory");
  if (!e.plan.model.empty() && e.plan.model != e.model)
    bad("plan", "is for model '" + cito::Excerpt(e.plan.model) + "', the entry's model is '" + cito::Excerpt(e.model) + "'");
  for (const auto& other : before) {
    if (other->id == e.id) bad("id", "same as an earlier entry's");
    if (other->signature == e.signature && other->features.size() != e.features.size())
      bad("features", std::to_string(e.features.size()) + " numbers, other entries of its signature have " +
                          std::to_string(other->features.size()));
  }
  // Adaptation re-reads the entry's problem and lays its plan on that horizon. (An entry without
  // one, as tests build, is only a point in feature space.)
  if (e.problem_yaml.empty()) return;
  cito::ProblemDefinition problem;
  try {
    problem = cito::ParseProblem(e.problem_yaml, "problem_yaml");
  } catch (const cito::ProblemError& ex) {
    bad(ex.field(), ex.message());
  }
  // The library's features and adaptation are the planar models' (docs/warmstart.md).
  if (problem.quadruped) bad("problem_yaml", "is for model 'quadruped': the library holds the planar models only");
  if (problem.model->name() != e.model)
    bad("problem_yaml", "is for model '" + problem.model->name() + "', the entry's model is '" + cito::Excerpt(e.model) + "'");
  try {
    cito::CheckWarmStart(e.plan, problem, "plan");
  } catch (const cito::ProblemError& ex) {
    bad(ex.field(), ex.message());
  }
}

uint64_t LibraryChecksum(const std::string& body) { return Fnv1a64(body); }

TrajectoryLibrary TrajectoryLibrary::Load(const std::string& path, LibraryOptions options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return TrajectoryLibrary(options);
    throw LibraryFileError(path + ": cannot read: " + std::strerror(errno));
  }
  std::stringstream contents;
  contents << in.rdbuf();
  return Parse(contents.str(), path, options);
}

TrajectoryLibrary TrajectoryLibrary::Parse(const std::string& contents, const std::string& path,
                                           LibraryOptions options) {
  TrajectoryLibrary lib(options);
  const size_t newline = contents.find('\n');
  const std::string header = contents.substr(0, newline);
  std::string text = newline == std::string::npos ? std::string() : contents.substr(newline + 1);
  if (!text.empty() && text.back() == '\n') text.pop_back();
  char tag[64] = {0};
  int version = 0;
  size_t count = 0;
  unsigned long long sum = 0;
  if (std::sscanf(header.c_str(), "%63s %d %zu %llx", tag, &version, &count, &sum) != 4 ||
      std::string(tag) != kFormatTag)
    throw LibraryFileError(path + ": not a footfall trajectory library (bad header line)");
  if (version != kFormatVersion)
    throw LibraryFileError(path + ": format version " + std::to_string(version) + ", this build reads " +
                           std::to_string(kFormatVersion));
  if (Fnv1a64(text) != sum) throw LibraryFileError(path + ": checksum mismatch (truncated or corrupt file)");
  try {
    const nlohmann::json body = nlohmann::json::parse(text);
    lib.next_id_ = body.at("next_id").get<uint64_t>();
    const auto& entries = body.at("entries");
    if (entries.size() != count) throw LibraryFileError(path + ": header says " + std::to_string(count) + " entries");
    for (size_t i = 0; i < entries.size(); ++i) {
      const auto& j = entries[i];
      auto e = std::make_unique<LibraryEntry>();
      e->id = j.at("id").get<std::string>();
      e->model = j.at("model").get<std::string>();
      e->signature = j.at("signature").get<std::string>();
      const auto f = j.at("features").get<std::vector<double>>();
      e->features = Eigen::Map<const Eigen::VectorXd>(f.data(), static_cast<Eigen::Index>(f.size()));
      e->problem_yaml = j.at("problem_yaml").get<std::string>();
      e->plan = cito::PlanFromJson(j.at("plan").dump());
      e->cost = j.at("cost").get<double>();
      e->strategy = j.at("strategy").get<std::string>();
      e->solve_time_s = j.at("solve_time_s").get<double>();
      e->iterations = j.at("iterations").get<int>();
      e->created_unix_ns = j.at("created_unix_ns").get<uint64_t>();
      e->last_used_unix_ns = j.at("last_used_unix_ns").get<uint64_t>();
      e->uses = j.at("uses").get<uint64_t>();
      CheckEntry(*e, i, lib.entries_);
      lib.entries_.push_back(std::move(e));
    }
  } catch (const LibraryFileError& ex) {
    const std::string what = ex.what();
    if (what.rfind(path + ": ", 0) == 0) throw;
    throw LibraryFileError(path + ": " + what);  // an entry's error, named by CheckEntry
  } catch (const std::exception& ex) {
    throw LibraryFileError(path + ": " + ex.what());
  }
  return lib;
}

}  // namespace footfall::warmstart
