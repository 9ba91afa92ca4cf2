#pragma once
// The project's topics and their QoS: one table, shared by both backends (docs/architecture.md,
// "QoS table").

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "amsys/transport/messages.hpp"

namespace amsys::transport {

enum class Reliability : std::uint8_t { best_effort, reliable };
enum class Durability : std::uint8_t { volatile_, transient_local };

struct Qos {
  Reliability reliability = Reliability::reliable;
  int history_depth = 1;  // keep-last depth; 0 means keep-all
  Durability durability = Durability::volatile_;
  std::chrono::nanoseconds deadline{0};          // 0: none
  std::chrono::nanoseconds liveliness_lease{0};  // 0: infinite (automatic liveliness)
  // Reliable writers: how often a heartbeat asks the readers to acknowledge. 0: the backend's
  // default (Fast DDS 50 ms). Per writer on Fast DDS only: Cyclone DDS 0.10 has no per-writer
  // heartbeat setting. Its one knob, Internal/HeartbeatInterval, is domain configuration, so a
  // Cyclone participant in lockstep mode sets it for its whole domain to kLockstepHeartbeatPeriod
  // (the period of every lockstep topic that has one), and in realtime mode leaves Cyclone to
  // schedule heartbeats itself (docs/architecture.md, "QoS table").
  std::chrono::nanoseconds heartbeat_period{0};
};

enum class TopicId : std::uint8_t {
  measurement,
  state_estimate,
  actuator_command,
  controller_status,
  trajectory,
  task_goal,
  fault_command,
  payload_event,
  plant_fault_state,
  health,
  fault_diagnosis,
  truth,
  latency_ping,
  latency_pong,
};

// How the control loop runs (docs/architecture.md, "Services, time and loop modes"): lockstep makes
// the control-path topics reliable so that no sample of the loop is ever lost.
enum class LoopMode : std::uint8_t { realtime, lockstep };

struct TopicSpec {
  TopicId id;
  std::string_view name;  // DDS topic name
  msg::MessageKind kind;  // the message type carried
  bool control_path;      // measurement, estimate and command: rate = control rate
  Qos qos;                // realtime-mode QoS; see topic_qos() for lockstep
  std::string_view rate;  // documentation: expected rate
};

// All topics, in TopicId order.
std::span<const TopicSpec> all_topics();
const TopicSpec& topic_spec(TopicId id);
// Looks a topic up by its DDS name or by its short name ("measurement" for "amsys/measurement").
std::optional<TopicId> find_topic(std::string_view name);

// QoS of a topic for a loop mode and control period (deadlines scale with the period).
Qos topic_qos(TopicId id, LoopMode mode = LoopMode::realtime,
              std::chrono::nanoseconds control_period = std::chrono::milliseconds(1));

// Deadline of the control-path topics in control periods: 3 on one host (docs/architecture.md,
// "QoS table").
inline constexpr int kControlDeadlinePeriods = 3;
// Lockstep: the plant waits until every reliable reader has acknowledged truth and measurements
// every kLockstepAckEvery steps; the recorded topics keep kLockstepHistoryDepth samples, so a
// reader that far behind loses none (no more than kLockstepAckEvery + 1 samples are ever
// unacknowledged). The writers ask for acknowledgments every kLockstepHeartbeatPeriod, so such a
// wait is short: Fast DDS per writer, Cyclone DDS for the whole participant (its heartbeat
// interval is a domain setting; 100 ms by default, which made each wait about 150 ms and three
// quarters of a lockstep run's wall time). Each wait still takes a heartbeat period or two, so
// the waits are few: a deep history (4096 samples of each recorded topic, a few MB per process)
// lets the plant wait only every 3584 steps, 20 times in a 70 s run at 1 kHz instead of 137
// (docs/benchmarks.md, "Lockstep over DDS").
inline constexpr int kLockstepAckEvery = 3584;
inline constexpr int kLockstepHistoryDepth = 4096;
inline constexpr std::chrono::milliseconds kLockstepHeartbeatPeriod{5};
static_assert(kLockstepAckEvery < kLockstepHistoryDepth);
// Liveliness lease of every writer: a killed service is noticed within this time.
inline constexpr std::chrono::milliseconds kLivelinessLease{500};

}  // namespace amsys::transport
