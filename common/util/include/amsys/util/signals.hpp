#pragma once

#include <chrono>

namespace amsys::util {

// Installs SIGINT/SIGTERM handlers that only set a flag; loops poll `shutdown_requested()`
// and shut down cleanly. Safe to call more than once.
void install_shutdown_handlers();
bool shutdown_requested();
// The signal that asked for shutdown, 0 if none.
int shutdown_signal();
// Sleeps until shutdown is requested or `timeout` passes; returns true on shutdown.
bool wait_for_shutdown(std::chrono::nanoseconds timeout);
// For tests and for executables that end on their own: marks shutdown as requested.
void request_shutdown();

}  // namespace amsys::util
