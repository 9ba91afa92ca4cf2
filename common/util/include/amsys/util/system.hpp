#pragma once

#include <cstdint>
#include <string>

namespace amsys::util {

// Monotonic clock in integer nanoseconds.
std::int64_t monotonic_ns();

// Pins the calling thread to one CPU core; throws std::runtime_error naming the core on failure.
void pin_to_cpu(int core);

// Tries SCHED_FIFO at `priority`; returns false (and leaves the policy alone) if not permitted.
bool try_realtime_priority(int priority);

// Environment variable or `fallback` when unset or empty.
std::string env_or(const char* name, const std::string& fallback);

}  // namespace amsys::util
