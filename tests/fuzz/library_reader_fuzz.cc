// Fuzz target: the warm-start library reader (warmstart/trajectory_library.h). Each input is
// read twice: as it is (header, checksum), and with the header's checksum replaced by the body's
// own, so that mutations reach the JSON and the entry checks behind the checksum. Contract: Parse
// returns or throws LibraryFileError naming the file and, for an entry, the entry and field; a
// library it returns answers a query on each entry's own features.
#include <cstdint>
#include <cstdio>
#include <string>

#include "footfall/warmstart/trajectory_library.h"

namespace {

using footfall::warmstart::LibraryFileError;
using footfall::warmstart::TrajectoryLibrary;

void ReadAndQuery(const std::string& contents) {
  try {
    const TrajectoryLibrary lib = TrajectoryLibrary::Parse(contents, "fuzz.ffl");
    for (const auto& e : lib.entries()) (void)lib.Nearest(e->signature, e->features, e->plan.trajectory.back().t, 3);
  } catch (const LibraryFileError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string contents(reinterpret_cast<const char*>(data), size);
  ReadAndQuery(contents);
  const size_t newline = contents.find('\n');
  if (newline == std::string::npos) return 0;
  char tag[64] = {0};
  int version = 0;
  size_t count = 0;
  if (std::sscanf(contents.c_str(), "%63s %d %zu", tag, &version, &count) != 3) return 0;
  std::string body = contents.substr(newline + 1);
  const std::string checked = body.empty() || body.back() != '\n' ? body : body.substr(0, body.size() - 1);
  char header[160];
  std::snprintf(header, sizeof header, "%s %d %zu %016llx\n", tag, version, count,
                static_cast<unsigned long long>(footfall::warmstart::LibraryChecksum(checked)));
  ReadAndQuery(header + body);
  return 0;
}
