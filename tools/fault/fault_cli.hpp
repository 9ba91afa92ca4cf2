#pragma once
// amsys-fault's argument checks, message building and output text, apart from DDS so that tests
// check them in-process. Every check throws amsys::UsageError with a one-line reason naming the
// flag; the executable turns that into exit 2 before it creates any DDS entity.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "amsys/transport/messages.hpp"

namespace amsys::fault {

// Heaviest payload the CLI accepts (the vehicle's payload model is a point mass of about 0.15 kg).
inline constexpr double kMaxPayloadKg = 1.0;
// Plant times and durations are given in seconds and sent in integer ns; this keeps them far
// from the int64 range.
inline constexpr double kMaxSeconds = 1e9;

// The flags of `inject` as typed (numbers still text, so a malformed one gets our message).
struct InjectArgs {
  std::string actuator;               // rotor1..rotor4, joint1, joint2
  std::string loss;                   // 0..1
  std::string drag_ratio_gain = "1";  // > 0; must stay 1 for a joint
  std::optional<std::string> at;      // plant seconds >= 0; unset: at once
  std::string ramp = "0";             // seconds >= 0
  std::string duration = "0";         // seconds >= 0; 0: until cleared
};

struct ClearArgs {
  std::optional<std::string> actuator;
  bool all = false;
};

struct PayloadArgs {
  std::optional<std::string> attach_kg;
  bool release = false;
};

// A finite number; `flag` names it in the error ("--loss: 'abc' is not a number").
double parse_number(std::string_view text, std::string_view flag);
// Seconds: finite, >= 0 and below kMaxSeconds; returned in integer nanoseconds.
std::int64_t parse_seconds_ns(std::string_view text, std::string_view flag);
// Actuator index 0..5 (u order: rotor1..rotor4, joint1, joint2).
int parse_actuator(std::string_view name);
// --timeout: finite and > 0.
double parse_timeout(std::string_view text);

// Validated messages; seq and stamp_ns are left 0 (the CLI has no plant time), command_id set.
msg::FaultCommand build_inject(const InjectArgs& args, std::uint32_t command_id);
msg::FaultCommand build_clear(const ClearArgs& args, std::uint32_t command_id);
msg::PayloadEvent build_payload(const PayloadArgs& args, std::uint32_t command_id);

// A random non-zero 32-bit id (0 is what a plant that applied nothing yet reports).
std::uint32_t random_command_id();

// The efficiency the plant applies to actuator 0..5 now (thrust for rotors, torque for joints).
double applied_efficiency(const msg::PlantFaultState& state, int actuator);

// One line on what the plant did with a confirmed command (its state echoes the command id):
// "plant applied: rotor2 thrust efficiency 0.70 (loss 0.30) at t=12.345 s", or for a command
// whose start lies ahead of the plant's time "scheduled: rotor2 loss 0.30 at t=20.000 s (plant
// time now 12.345 s)".
std::string describe_confirmation(const msg::FaultCommand& sent, const msg::PlantFaultState& state);
std::string describe_confirmation(const msg::PayloadEvent& sent, const msg::PlantFaultState& state);

// `status`: the state as readable lines (efficiencies, payload, failsafe, counters).
std::string describe_state(const msg::PlantFaultState& state);

}  // namespace amsys::fault
