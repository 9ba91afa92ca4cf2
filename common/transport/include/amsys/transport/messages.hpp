#pragma once
// The project's message types, one plain struct per IDL struct of idl/amsys.idl.
//
// Each type is described once, by a field list macro AMSYS_<TYPE>_FIELDS(F) whose entries are
// F(cpp_type, name, unit). From that one list come: the struct itself, the field visitor used by
// JSON (amsys-topic) and CSV (amsys-record), and both vendors' conversions (common/transport/src).
// A field list that disagrees with the IDL fails to compile in the vendor mapping, so the two
// cannot drift apart silently. To add a topic type see docs/architecture.md, "Adding a topic".

#include <array>
#include <cstdint>

namespace amsys::msg {

using F64x2 = std::array<double, 2>;
using F64x3 = std::array<double, 3>;
using F64x4 = std::array<double, 4>;
using F64x6 = std::array<double, 6>;
using F64x8 = std::array<double, 8>;
using F64x9 = std::array<double, 9>;
using I64x6 = std::array<std::int64_t, 6>;
using Boolx6 = std::array<bool, 6>;
using Text64 = std::array<char, 64>;

#define AMSYS_MEASUREMENT_FIELDS(F) \
  F(std::uint64_t, seq, "-")        \
  F(std::int64_t, stamp_ns, "ns")   \
  F(F64x8, q, "m|rad")              \
  F(std::int64_t, send_ns, "ns")

#define AMSYS_STATE_ESTIMATE_FIELDS(F)          \
  F(std::uint64_t, seq, "-")                    \
  F(std::int64_t, stamp_ns, "ns")               \
  F(std::uint64_t, measurement_seq, "-")        \
  F(F64x8, q, "m|rad")                          \
  F(F64x8, qd, "m/s|rad/s")                     \
  F(F64x8, q_measured, "m|rad")                 \
  F(std::int64_t, measurement_send_ns, "ns")    \
  F(std::int64_t, measurement_receive_ns, "ns") \
  F(std::int64_t, send_ns, "ns")                \
  F(std::uint32_t, refused_inputs, "-")

#define AMSYS_ACTUATOR_COMMAND_FIELDS(F)        \
  F(std::uint64_t, seq, "-")                    \
  F(std::int64_t, stamp_ns, "ns")               \
  F(std::uint64_t, measurement_seq, "-")        \
  F(F64x6, u, "N|N*m")                          \
  F(std::uint64_t, estimate_seq, "-")           \
  F(std::int64_t, measurement_send_ns, "ns")    \
  F(std::int64_t, measurement_receive_ns, "ns") \
  F(std::int64_t, estimate_send_ns, "ns")       \
  F(std::int64_t, estimate_receive_ns, "ns")    \
  F(std::int64_t, send_ns, "ns")                \
  F(std::uint32_t, refused_inputs, "-")

#define AMSYS_CONTROLLER_STATUS_FIELDS(F)   \
  F(std::uint64_t, seq, "-")                \
  F(std::int64_t, stamp_ns, "ns")           \
  F(std::uint64_t, measurement_seq, "-")    \
  F(F64x8, tau_dis, "N|N*m")                \
  F(F64x8, qdd_des, "m/s^2|rad/s^2")        \
  F(F64x2, attitude_ref, "rad")             \
  F(F64x8, tau_des, "N|N*m")                \
  F(F64x6, u_unclipped, "N|N*m")            \
  F(std::uint32_t, active_constraints, "-") \
  F(std::uint32_t, qp_iterations, "-")      \
  F(std::uint32_t, guard_clips, "-")        \
  F(std::int64_t, solve_time_ns, "ns")      \
  F(double, heading_authority, "-")

#define AMSYS_TRAJECTORY_SEGMENT_FIELDS(F) \
  F(std::uint64_t, seq, "-")               \
  F(std::int64_t, stamp_ns, "ns")          \
  F(std::uint32_t, segment_id, "-")        \
  F(std::uint32_t, segment_count, "-")     \
  F(std::uint32_t, plan_id, "-")           \
  F(std::int64_t, t0_ns, "ns")             \
  F(std::int64_t, duration_ns, "ns")       \
  F(F64x6, p0, "m|rad")                    \
  F(F64x6, v0, "m/s|rad/s")                \
  F(F64x6, a0, "m/s^2|rad/s^2")            \
  F(F64x6, pf, "m|rad")                    \
  F(F64x6, vf, "m/s|rad/s")                \
  F(F64x6, af, "m/s^2|rad/s^2")            \
  F(std::uint32_t, refused_goals, "-")

#define AMSYS_TASK_GOAL_FIELDS(F)    \
  F(std::uint64_t, seq, "-")         \
  F(std::int64_t, stamp_ns, "ns")    \
  F(std::uint32_t, goal_id, "-")     \
  F(std::int64_t, start_ns, "ns")    \
  F(std::int64_t, duration_ns, "ns") \
  F(F64x3, position, "m")            \
  F(F64x9, rotation, "-")

#define AMSYS_FAULT_COMMAND_FIELDS(F) \
  F(std::uint64_t, seq, "-")          \
  F(std::int64_t, stamp_ns, "ns")     \
  F(std::uint32_t, command_id, "-")   \
  F(std::uint8_t, action, "-")        \
  F(std::uint8_t, actuator, "-")      \
  F(double, loss, "-")                \
  F(double, drag_ratio_gain, "-")     \
  F(std::int64_t, at_ns, "ns")        \
  F(std::int64_t, ramp_ns, "ns")      \
  F(std::int64_t, duration_ns, "ns")

#define AMSYS_PAYLOAD_EVENT_FIELDS(F) \
  F(std::uint64_t, seq, "-")          \
  F(std::int64_t, stamp_ns, "ns")     \
  F(std::uint32_t, command_id, "-")   \
  F(std::uint8_t, action, "-")        \
  F(double, mass_kg, "kg")            \
  F(std::int64_t, at_ns, "ns")

#define AMSYS_PLANT_FAULT_STATE_FIELDS(F) \
  F(std::uint64_t, seq, "-")              \
  F(std::int64_t, stamp_ns, "ns")         \
  F(F64x4, thrust_efficiency, "-")        \
  F(F64x4, drag_ratio_gain, "-")          \
  F(F64x2, torque_efficiency, "-")        \
  F(bool, payload_attached, "-")          \
  F(double, payload_mass_kg, "kg")        \
  F(std::uint8_t, failsafe, "-")          \
  F(std::uint32_t, last_command_id, "-")  \
  F(std::uint32_t, refused_commands, "-") \
  F(std::uint32_t, missed_deadlines, "-") \
  F(std::uint32_t, clip_count, "-")       \
  F(std::uint32_t, stale_commands, "-")   \
  F(std::uint32_t, refused_events, "-")

#define AMSYS_HEALTH_FIELDS(F)            \
  F(std::uint8_t, service_id, "-")        \
  F(std::uint64_t, seq, "-")              \
  F(std::int64_t, stamp_ns, "ns")         \
  F(std::uint8_t, state, "-")             \
  F(std::uint32_t, missed_deadlines, "-") \
  F(std::uint32_t, liveliness_lost, "-")  \
  F(Text64, last_error, "-")              \
  F(std::uint32_t, refused_samples, "-")

#define AMSYS_FAULT_DIAGNOSIS_FIELDS(F) \
  F(std::uint64_t, seq, "-")            \
  F(std::int64_t, stamp_ns, "ns")       \
  F(Boolx6, faulty, "-")                \
  F(F64x6, estimated_loss, "-")         \
  F(I64x6, detected_ns, "ns")

#define AMSYS_TRUTH_FIELDS(F)     \
  F(std::uint64_t, seq, "-")      \
  F(std::int64_t, stamp_ns, "ns") \
  F(F64x8, q, "m|rad")            \
  F(F64x8, qd, "m/s|rad/s")       \
  F(F64x3, ee_position, "m")      \
  F(F64x9, ee_rotation, "-")      \
  F(F64x6, u_applied, "N|N*m")

#define AMSYS_LATENCY_PING_FIELDS(F) \
  F(std::uint64_t, seq, "-")         \
  F(std::int64_t, send_ns, "ns")     \
  F(Measurement, payload, "-")

#define AMSYS_LATENCY_PONG_FIELDS(F) \
  F(std::uint64_t, seq, "-")         \
  F(std::int64_t, send_ns, "ns")     \
  F(ActuatorCommand, payload, "-")

// Every message type: M(CppType, FIELDS_MACRO). Nested types come before the types that hold them.
#define AMSYS_MESSAGES(M)                               \
  M(Measurement, AMSYS_MEASUREMENT_FIELDS)              \
  M(StateEstimate, AMSYS_STATE_ESTIMATE_FIELDS)         \
  M(ActuatorCommand, AMSYS_ACTUATOR_COMMAND_FIELDS)     \
  M(ControllerStatus, AMSYS_CONTROLLER_STATUS_FIELDS)   \
  M(TrajectorySegment, AMSYS_TRAJECTORY_SEGMENT_FIELDS) \
  M(TaskGoal, AMSYS_TASK_GOAL_FIELDS)                   \
  M(FaultCommand, AMSYS_FAULT_COMMAND_FIELDS)           \
  M(PayloadEvent, AMSYS_PAYLOAD_EVENT_FIELDS)           \
  M(PlantFaultState, AMSYS_PLANT_FAULT_STATE_FIELDS)    \
  M(Health, AMSYS_HEALTH_FIELDS)                        \
  M(FaultDiagnosis, AMSYS_FAULT_DIAGNOSIS_FIELDS)       \
  M(Truth, AMSYS_TRUTH_FIELDS)                          \
  M(LatencyPing, AMSYS_LATENCY_PING_FIELDS)             \
  M(LatencyPong, AMSYS_LATENCY_PONG_FIELDS)

#define AMSYS_DECLARE_FIELD(type, name, unit) type name{};
#define AMSYS_DECLARE_MESSAGE(Type, FIELDS)       \
  struct Type {                                   \
    FIELDS(AMSYS_DECLARE_FIELD)                   \
    bool operator==(const Type&) const = default; \
  };
AMSYS_MESSAGES(AMSYS_DECLARE_MESSAGE)
#undef AMSYS_DECLARE_MESSAGE
#undef AMSYS_DECLARE_FIELD

// Which message a C++ type is; the index into the backends' type tables.
enum class MessageKind : std::uint8_t {
#define AMSYS_KIND(Type, FIELDS) Type,
  AMSYS_MESSAGES(AMSYS_KIND)
#undef AMSYS_KIND
};

template <class T>
struct MessageTraits;
#define AMSYS_TRAITS(Type, FIELDS)                                \
  template <>                                                     \
  struct MessageTraits<Type> {                                    \
    static constexpr MessageKind kind = MessageKind::Type;        \
    static constexpr const char* name = #Type;                    \
    static constexpr const char* idl_name = "amsys::dds::" #Type; \
  };
AMSYS_MESSAGES(AMSYS_TRAITS)
#undef AMSYS_TRAITS

template <class T>
concept Message = requires {
  MessageTraits<T>::kind;
};

// Calls v(name, field, unit) for each field of a message, in IDL order.
#define AMSYS_VISIT_FIELD(type, name, unit) v(#name, m.name, unit);
#define AMSYS_VISITOR(Type, FIELDS)           \
  template <class V>                          \
  void for_each_field(Type& m, V&& v) {       \
    FIELDS(AMSYS_VISIT_FIELD)                 \
  }                                           \
  template <class V>                          \
  void for_each_field(const Type& m, V&& v) { \
    FIELDS(AMSYS_VISIT_FIELD)                 \
  }
AMSYS_MESSAGES(AMSYS_VISITOR)
#undef AMSYS_VISITOR
#undef AMSYS_VISIT_FIELD

// Calls f.template operator()<T>() for the message type of `kind` (for tools that pick the
// type at run time, such as amsys-topic).
template <class F>
decltype(auto) visit_kind(MessageKind kind, F&& f) {
  switch (kind) {
#define AMSYS_CASE(Type, FIELDS) \
  case MessageKind::Type:        \
    return f.template operator()<Type>();
    AMSYS_MESSAGES(AMSYS_CASE)
#undef AMSYS_CASE
  }
  return f.template operator()<Measurement>();
}

// Fixed codes used in message fields.
enum class FaultAction : std::uint8_t { inject = 0, clear = 1, clear_all = 2 };
enum class PayloadAction : std::uint8_t { attach = 0, release = 1 };
enum class HealthState : std::uint8_t { ok = 0, degraded = 1, lost = 2 };
enum class FailsafeState : std::uint8_t { normal = 0, holding = 1, safe_descent = 2 };
enum class ServiceId : std::uint8_t {
  plant = 0,
  estimator = 1,
  planner = 2,
  controller = 3,
  supervisor = 4
};

}  // namespace amsys::msg
