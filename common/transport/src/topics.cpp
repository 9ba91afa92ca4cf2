#include "amsys/transport/topics.hpp"

#include <array>
#include <stdexcept>

namespace amsys::transport {
namespace {
using namespace std::chrono_literals;
using msg::MessageKind;

constexpr Qos control_path_qos() {
  return Qos{Reliability::best_effort, 1, Durability::volatile_, 3ms, kLivelinessLease};
}

// The QoS table of docs/architecture.md ("QoS table"), which prints it with its reasons.
const std::array<TopicSpec, 14> kTopics{{
    {TopicId::measurement, "amsys/measurement", MessageKind::Measurement, true, control_path_qos(),
     "control rate"},
    {TopicId::state_estimate, "amsys/state_estimate", MessageKind::StateEstimate, true,
     control_path_qos(), "control rate"},
    {TopicId::actuator_command, "amsys/actuator_command", MessageKind::ActuatorCommand, true,
     control_path_qos(), "control rate"},
    {TopicId::controller_status, "amsys/controller_status", MessageKind::ControllerStatus, false,
     Qos{Reliability::best_effort, 1, Durability::volatile_, 0ms, kLivelinessLease},
     "control rate"},
    {TopicId::trajectory, "amsys/trajectory", MessageKind::TrajectorySegment, false,
     Qos{Reliability::reliable, 32, Durability::transient_local, 0ms, kLivelinessLease},
     "on change"},
    {TopicId::task_goal, "amsys/task_goal", MessageKind::TaskGoal, false,
     Qos{Reliability::reliable, 32, Durability::transient_local, 0ms, 0ms}, "on change"},
    {TopicId::fault_command, "amsys/fault_command", MessageKind::FaultCommand, false,
     Qos{Reliability::reliable, 64, Durability::transient_local, 0ms, 0ms}, "on change"},
    {TopicId::payload_event, "amsys/payload_event", MessageKind::PayloadEvent, false,
     Qos{Reliability::reliable, 64, Durability::transient_local, 0ms, 0ms}, "on change"},
    {TopicId::plant_fault_state, "amsys/plant_fault_state", MessageKind::PlantFaultState, false,
     Qos{Reliability::reliable, 1, Durability::transient_local, 500ms, kLivelinessLease},
     "10 Hz and on change"},
    {TopicId::health, "amsys/health", MessageKind::Health, false,
     Qos{Reliability::reliable, 1, Durability::transient_local, 500ms, kLivelinessLease},
     "10 Hz per service"},
    {TopicId::fault_diagnosis, "amsys/fault_diagnosis", MessageKind::FaultDiagnosis, false,
     Qos{Reliability::reliable, 1, Durability::transient_local, 0ms, kLivelinessLease}, "10 Hz"},
    {TopicId::truth, "amsys/truth", MessageKind::Truth, false,
     Qos{Reliability::best_effort, 1, Durability::volatile_, 0ms, 0ms}, "control rate"},
    {TopicId::latency_ping, "amsys/latency_ping", MessageKind::LatencyPing, false,
     Qos{Reliability::reliable, 1, Durability::volatile_, 0ms, 0ms}, "benchmark"},
    {TopicId::latency_pong, "amsys/latency_pong", MessageKind::LatencyPong, false,
     Qos{Reliability::reliable, 1, Durability::volatile_, 0ms, 0ms}, "benchmark"},
}};
}  // namespace

std::span<const TopicSpec> all_topics() {
  return kTopics;
}

const TopicSpec& topic_spec(TopicId id) {
  const auto index = static_cast<std::size_t>(id);
  if (index >= kTopics.size()) throw std::out_of_range("unknown topic id");
  return kTopics[index];
}

std::optional<TopicId> find_topic(std::string_view name) {
  for (const TopicSpec& t : kTopics) {
    if (t.name == name || t.name.substr(t.name.find('/') + 1) == name) return t.id;
  }
  return std::nullopt;
}

Qos topic_qos(TopicId id, LoopMode mode, std::chrono::nanoseconds control_period) {
  const TopicSpec& spec = topic_spec(id);
  Qos qos = spec.qos;
  if (spec.control_path) {
    qos.deadline = control_period * kControlDeadlinePeriods;
    if (mode == LoopMode::lockstep) {
      // Every sample matters in lockstep; the plant waits for the answer to each measurement.
      qos.reliability = Reliability::reliable;
      qos.deadline = std::chrono::nanoseconds{0};
    }
  }
  if (mode == LoopMode::lockstep &&
      (spec.control_path || id == TopicId::truth || id == TopicId::controller_status)) {
    // What the recorder assembles into the amsys-sim layout: reliable, and deep enough for a
    // reader kLockstepAckEvery steps behind (the plant waits for acknowledgments that often),
    // with heartbeats frequent enough that such a wait is short. Transient-local: a reader whose
    // side of the match completes after the writer's has begun (the writer counts it matched, it
    // does not know the writer yet) still gets the samples written meanwhile. A volatile reader
    // need not: the recorder lost the first 55 truth samples of a Fast DDS run that way.
    qos.reliability = Reliability::reliable;
    qos.durability = Durability::transient_local;
    qos.history_depth = kLockstepHistoryDepth;
    qos.heartbeat_period = kLockstepHeartbeatPeriod;
  }
  return qos;
}

}  // namespace amsys::transport
