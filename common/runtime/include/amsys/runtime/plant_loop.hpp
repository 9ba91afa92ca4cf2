#pragma once
// The plant service's two loops without DDS: what it does each period with the node, and when it
// publishes. The plant service connects a PlantPort to its writers; the tests connect one to
// in-process readers (tests/services/test_core_plant_loop.cpp).
//
// Lockstep (docs/architecture.md, "Services, time and loop modes"): the plant publishes measurement
// k and steps only once the command answering k is in. The step and the next measurement are made
// at once in the thread that delivers the command (PlantLoop::on_command), so that each period
// costs the loop's three hops and no fourth wake-up. The plant's own thread paces the loop to its
// slowest reliable reader every `ack_every` steps (so that no history of `ack_every` samples is
// overrun), re-sends a measurement that seems lost, and gives up on one after `give_up` (stepping
// with the last valid command, counted as a miss).
//
// Realtime: the plant steps on the wall clock at the control rate, applies the latest valid
// command, and falls back to the failsafe when commands stop (PlantNode, FailsafeLog).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "amsys/runtime/loop_latency.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/runtime/refusals.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

// Where the plant's outputs go.
struct PlantPort {
  // Measurement and truth of a sample (every period).
  std::function<void(const model::PlantSample&)> publish;
  // Lockstep: the measurement of a sample again, when its answer seems lost (the truth is not
  // sent twice: its readers are reliable and would count a second copy as a late sample).
  std::function<void(const model::PlantSample&)> resend;
  // The fault state (on change and every 100 ms of plant time).
  std::function<void(const msg::PlantFaultState&)> publish_state;
  // Lockstep: wait until every reliable reader has acknowledged what was published so far;
  // false after `timeout`.
  std::function<bool(std::chrono::nanoseconds timeout)> wait_for_acks;
};

struct PlantLoopOptions {
  bool lockstep = false;
  std::uint64_t steps = 0;         // 0: until stop is requested
  std::uint64_t ack_every = 3584;  // amsys-plant gives transport::kLockstepAckEvery
  std::chrono::milliseconds resend_after{200};
  std::chrono::milliseconds give_up{10000};
  std::chrono::seconds ack_timeout{5};
};

// What happened in a run, for the plant's last log line.
struct PlantLoopCounts {
  std::uint64_t steps = 0;
  std::uint64_t overruns = 0;         // realtime: woken more than a period late
  std::uint64_t lockstep_misses = 0;  // lockstep: measurements given up on
  std::uint64_t resends = 0;          // lockstep: measurements published again
  std::uint64_t ack_timeouts = 0;     // lockstep: readers that did not acknowledge in time
  std::int64_t loop_ns = 0;           // wall time of the loop, first measurement to last step
  std::int64_t ack_wait_ns = 0;       // lockstep: of it, waiting for acknowledgments
  std::uint64_t stale_commands = 0;   // lockstep: answers to an earlier measurement
};

class PlantLoop {
 public:
  // The loop owns no node: `node` is the caller's, and every use of it goes through this loop
  // under its mutex.
  PlantLoop(PlantNode& node, PlantPort port, PlantLoopOptions options);

  // From the command reader's thread; `receive_ns`: its receipt on the wall clock
  // (util::wall_clock_ns), for the loop latency (0: not measured).
  void on_command(const msg::ActuatorCommand& c, std::int64_t receive_ns = 0);
  void on_fault(const msg::FaultCommand& f);
  void on_payload(const msg::PayloadEvent& p);

  // Lockstep start barrier: waits until `ready()` (checked at least every 50 ms and whenever a
  // fault or payload command arrives) or `stop()`; false when stopped.
  bool wait_until_ready(const std::function<bool(std::size_t events_received)>& ready,
                        const std::function<bool()>& stop);
  // Runs the loop until its steps are done or `stop()`; the plant's own thread.
  void run(const std::function<bool()>& stop);

  PlantLoopCounts counts() const;
  // Publishes the fault state now (at the start and at the end).
  void publish_state();
  // The plant's last words: where it stopped and what it counted.
  std::string summary() const;
  // The loop latency and the period counts (LoopLatency::to_json) with the holds (missed command
  // deadlines) and the overruns: the `latency` entry of metrics.json.
  nlohmann::json latency_json() const;

 private:
  void run_lockstep(const std::function<bool()>& stop);
  void run_realtime(const std::function<bool()>& stop);
  // With mutex_ held: one step, its outputs, the fault state when due.
  void step_and_publish(bool use_failsafe);
  void publish_state_locked();
  bool lockstep_done() const { return options_.steps > 0 && counts_.steps >= options_.steps; }

  PlantNode& node_;
  PlantPort port_;
  PlantLoopOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  PlantLoopCounts counts_;
  FailsafeLog failsafe_log_;
  LoopLatency latency_;
  // Refused commands, counted and logged (the plant node counts the invalid ones too).
  RefusalCounter invalid_commands_{"command"};
  RefusalCounter future_commands_{"command answering no measurement of this plant"};
  RefusalCounter stale_commands_{"stale command"};
  RefusalCounter duplicate_commands_{"duplicate command"};
  std::size_t events_received_ = 0;
  std::uint64_t state_seq_ = 0;
  std::int64_t last_state_ns_ = 0;
  bool started_ = false;    // lockstep: measurement 0 is out
  bool main_turn_ = false;  // lockstep: the next step waits for acknowledgments first
};

}  // namespace amsys::runtime
