#pragma once
/// @file tuning.h
/// @brief Process-level settings for the latency path, applied early in main before threads
///        start: a heap reserve (touched once at start-up and kept) and CPU affinity.
///
/// Heap reserve — why (docs/latency.md): on this project's VM the first touch of a page costs
/// 13–15 µs (the hypervisor fills its shadow page table on first access; MADV_POPULATE_WRITE does
/// not help, only a touch does), while the gateway and a long-running consumer grow their heaps by
/// a few pages per request (state kept for --forget-after, new DDS instances), and glibc gives
/// memory back (trim, munmap of blocks over 128 kB) only to fault it in again. Robotics middleware's
/// real-time practice is to lock and prefault the heap (ROS 2's real-time guidelines); this does the
/// prefaulting part, without privileges (no mlockall). ReserveHeap(bytes):
/// - one malloc arena for all threads (Fast DDS's listener threads run the services' handlers;
///   a per-thread arena would not see the reserve);
/// - blocks up to 32 MiB come from the heap and freed memory is not trimmed: a steady workload
///   reuses pages it has touched;
/// - `bytes` of heap are allocated, touched page by page and freed (about 15 µs per 4 kB page
///   here: 64 MiB take about 0.25 s at start-up).
/// ReserveHeap(0) changes nothing (glibc's defaults), e.g. for a short-lived command-line client.
///
/// CPU affinity — PinToCpus({1}) keeps the calling thread and the threads it starts afterwards on
/// the listed CPUs (so a main calls it before any thread exists: the whole process), e.g. a
/// planner's solver off the core where the gateway and the consumers run.

#include <cstddef>
#include <string>
#include <vector>

namespace footfall::services {

/// The reserve the services use unless `--heap-reserve` says otherwise (MiB).
inline constexpr int kDefaultHeapReserveMiB = 64;

/// See the file comment; `bytes` up to 1 GiB (the option's range). Logs (debug) what it did; never
/// fails (a failed allocation ends the touching early).
void ReserveHeap(size_t bytes);

/// Restricts the calling thread, and threads it starts afterwards, to `cpus` (empty: no change).
/// @throws std::runtime_error naming the CPU list if the system refuses it (e.g. no such CPU).
void PinToCpus(const std::vector<int>& cpus);

/// "0,2-3" → {0, 2, 3}; empty text → {}.
/// @throws std::invalid_argument naming the bad part.
std::vector<int> ParseCpuList(const std::string& text);

}  // namespace footfall::services
