#pragma once

#include <cstdint>
#include <string>

namespace amsys::util {

// Monotonic clock in integer nanoseconds.
std::int64_t monotonic_ns();

// Wall clock (CLOCK_REALTIME) in integer nanoseconds: the send and receive stamps of the loop
// latency (docs/architecture.md, "Loop latency"). The clock that chrony or PTP keeps in step
// across hosts; the loop figure compares two readings of the plant's own and needs no such sync.
std::int64_t wall_clock_ns();

// Pins the calling thread to one CPU core; throws std::runtime_error naming the core on failure.
void pin_to_cpu(int core);

// Tries SCHED_FIFO at `priority`; returns false (and leaves the policy alone) if not permitted.
bool try_realtime_priority(int priority);

// Tries mlockall(MCL_CURRENT | MCL_FUTURE): no page of the process (its code and the shared
// libraries' included) is reclaimed and faulted back from disk in the middle of a control
// period. Returns false with errno's text in `why` if not permitted (RLIMIT_MEMLOCK, no
// CAP_IPC_LOCK).
bool try_lock_memory(std::string& why);

// Tries to hold /dev/cpu_dma_latency at 0 us for the rest of the process's life (the kernel's
// PM QoS: no core enters an idle state deeper than polling while the file stays open), so that a
// wake-up does not first leave a deep idle state. Returns false with the reason in `why` (no such
// file, not permitted).
bool try_hold_cpu_dma_latency_zero(std::string& why);

// Environment variable or `fallback` when unset or empty.
std::string env_or(const char* name, const std::string& fallback);

}  // namespace amsys::util
