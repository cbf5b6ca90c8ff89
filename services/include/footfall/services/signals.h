#pragma once
/// @file signals.h
/// @brief Orderly shutdown on SIGINT / SIGTERM: the handler only sets a flag (and wakes waiters);
///        the process's main loop notices it and stops its writers and readers itself.
///
/// A second SIGINT or SIGTERM after the first one terminates the process at once (the default
/// action), so a stuck shutdown can still be interrupted.

#include <chrono>

namespace footfall::services {

/// Installs the SIGINT and SIGTERM handlers (idempotent). Call once, early in main, before threads
/// are started. Also ignores SIGPIPE (a closed output must not kill a process mid-write).
void InstallShutdownHandlers();

/// True once SIGINT/SIGTERM arrived or RequestShutdown() was called.
bool ShutdownRequested();

/// Asks for shutdown from inside the process (e.g. a fatal error on another thread); async-signal-safe.
void RequestShutdown();

/// Blocks until shutdown is requested or `timeout` elapses; true if shutdown was requested.
/// Any number of threads may wait at once; use it as the main loop's sleep.
bool WaitForShutdown(std::chrono::milliseconds timeout);

/// The signal that requested shutdown (SIGINT, SIGTERM), or 0 (none, or RequestShutdown()).
int ShutdownSignal();

}  // namespace footfall::services
