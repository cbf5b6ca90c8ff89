#include "footfall/services/tuning.h"

#include <malloc.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>

namespace footfall::services {

void ReserveHeap(size_t bytes) {
  if (bytes == 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  // glibc caps M_MMAP_THRESHOLD at 32 MiB on 64-bit (HEAP_MAX_SIZE / 2): larger blocks are mmap'ed
  // and returned on free whatever the settings, so the reserve is touched in blocks below it.
  constexpr size_t kMaxHeapBlock = size_t{32} << 20;
  (void)mallopt(M_ARENA_MAX, 1);
  (void)mallopt(M_MMAP_THRESHOLD, static_cast<int>(kMaxHeapBlock));
  // Keep what was touched: glibc trims the top chunk once it reaches the threshold, and the freed
  // reserve is one top chunk (--heap-reserve is at most 1 GiB, below this).
  (void)mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
  const long page_size = sysconf(_SC_PAGESIZE);
  const size_t page = page_size > 0 ? static_cast<size_t>(page_size) : 4096;
  // All blocks first, then free them all: they coalesce into one top chunk of touched pages.
  constexpr size_t kBlocks = 128;
  char* blocks[kBlocks] = {};
  size_t n = 0, touched = 0;
  for (; n < kBlocks && touched < bytes; ++n) {
    const size_t size = std::min(bytes - touched, kMaxHeapBlock - page);
    blocks[n] = static_cast<char*>(std::malloc(size));
    if (blocks[n] == nullptr) break;
    // volatile: the stores must happen (the first touch of each page is the point).
    for (size_t i = 0; i < size; i += page) static_cast<volatile char*>(blocks[n])[i] = 0;
    touched += size;
  }
  for (size_t i = 0; i < n; ++i) std::free(blocks[i]);
  spdlog::debug("heap reserve: {} MiB touched in {:.0f} ms", touched >> 20,
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

namespace {

/// A CPU number: digits only (no sign, no spaces), below CPU_SETSIZE.
bool ParseCpu(std::string_view digits, int& cpu) {
  if (digits.empty()) return false;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), cpu);
  return ec == std::errc() && end == digits.data() + digits.size() && cpu >= 0 && cpu < CPU_SETSIZE;
}

}  // namespace

std::vector<int> ParseCpuList(const std::string& text) {
  std::vector<int> cpus;
  if (text.empty()) return cpus;
  size_t start = 0;
  for (;;) {  // every comma-separated part, empty ones included ("1," and ",1" are errors)
    const size_t comma = text.find(',', start);
    const std::string_view part = std::string_view(text).substr(start, comma == std::string::npos ? std::string::npos
                                                                                                 : comma - start);
    const size_t dash = part.find('-');
    int first = 0, last = 0;
    bool ok;
    if (dash == std::string_view::npos) {
      ok = ParseCpu(part, first);
      last = first;
    } else {
      ok = ParseCpu(part.substr(0, dash), first) && ParseCpu(part.substr(dash + 1), last) && first <= last;
    }
    if (!ok)
      throw std::invalid_argument("CPU list '" + text + "': '" + std::string(part) +
                                  "' is not a CPU number or range (e.g. 0,2-3)");
    for (int c = first; c <= last; ++c) cpus.push_back(c);
    if (comma == std::string::npos) return cpus;
    start = comma + 1;
  }
}

void PinToCpus(const std::vector<int>& cpus) {
  if (cpus.empty()) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  std::string list;
  for (int c : cpus) {
    CPU_SET(c, &set);
    if (!list.empty()) list += ',';
    list += std::to_string(c);
  }
  if (sched_setaffinity(0, sizeof(set), &set) != 0)
    throw std::runtime_error("cannot run on CPUs " + list + ": " + std::strerror(errno));
  spdlog::debug("running on CPUs {}", list);
}

}  // namespace footfall::services
