#pragma once
// The plant service's core, without DDS: the model plant (common/model) plus what a real vehicle
// does around it: it refuses bad commands, applies scheduled faults and payload events at their
// plant time, and falls back to a documented failsafe when commands stop (docs/architecture.md,
// "Failsafe"). Its inputs and outputs are the messages of amsys/transport/messages.hpp: the plant
// service wires them to topics, amsys-sim to the other nodes in process.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "amsys/model/plant.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

struct FailsafeOptions {
  double command_deadline_s = 3e-3;  // 3 control periods: a command older than this is missed
  double grace_s = 0.02;             // hold the last valid command this long after the deadline
  double descent_rate_mps = 0.3;     // safe descent: vertical speed held by the failsafe
  double resume_blend_s = 0.05;      // back from failsafe: blend to the controller's command
  // Gains of the safe descent (docs: failsafe). Tuned in the closed loop of
  // tests/services/test_core_plant_node.cpp: roll/pitch poles near 10 rad/s (J ~ 0.018 kg m^2),
  // well below the joints' (~17 rad/s); the vertical PI critically damped at 1.5 rad/s.
  double attitude_kp = 2.0;      // N*m/rad, roll/pitch hold
  double attitude_kd = 0.3;      // N*m*s/rad
  double attitude_ki = 2.0;      // N*m/(rad*s): adapts the roll/pitch trim (faulty rotors)
  double yaw_kd = 0.05;          // N*m*s/rad, yaw rate damping
  double vertical_kv = 3.0;      // 1/s, vertical speed loop
  double vertical_ki = 2.25;     // 1/s^2: adapts the thrust trim (payload, faulty rotors)
  double joint_kp = 1.5;         // N*m/rad, joints held where failsafe began
  double joint_kd = 0.1;         // N*m*s/rad
  double trim_filter_s = 0.5;    // low-pass of the applied command the trim is taken from
  double thrust_trim_max = 0.5;  // |vertical trim| <= this times the nominal weight
  double moment_trim_max = 0.5;  // N*m, |roll/pitch/yaw trim|
};

// What the safe descent starts from and adapts: where the joints are held, and the trim the
// controller's recent commands carried (the low-passed applied command under the nominal
// allocation: its vertical force beyond the nominal weight, its moments, its joint torques; one
// command alone carries the controller's noise). That trim holds the payload and compensates
// faulty rotors the way the controller did; the integral terms then adapt it.
struct FailsafeState {
  model::Vec8 q_hold = model::Vec8::Zero();
  double vertical_trim = 0.0;          // N, world vertical, beyond the nominal weight
  double roll_trim = 0.0;              // N*m about x_b (phi row)
  double pitch_trim = 0.0;             // N*m about y_b (theta row)
  double yaw_trim = 0.0;               // N*m about z_b
  std::array<double, 2> joint_trim{};  // N*m
};

FailsafeState failsafe_start(const model::VehicleParams& nominal, const FailsafeOptions& o,
                             const model::Vec8& q, const model::Vec6& u_trim);

// Safe behaviour of the vehicle's own flight firmware when the controller is gone: hover thrust
// from the NOMINAL mass plus the trim, a slow controlled descent (PI on the vertical speed),
// level attitude (PID on roll/pitch, yaw rate damped), joints held (PD plus their last torque).
// It reads the vehicle's own state (the plant's truth stands in for its onboard sensors). Returns
// the command for this period and advances the integral terms of `state` by dt.
model::Vec6 failsafe_command(const model::VehicleParams& nominal, const FailsafeOptions& o,
                             const model::Vec8& q, const model::Vec8& qd, double dt,
                             FailsafeState& state);

// The plant's options, as the plant service and amsys-sim both build them: the period of
// `rate_hz`; with a scenario, its noise (on only if `noise` and the scenario's is enabled) and its
// initial configuration, else the vehicle file's noise and the hover at z = 1 m.
model::PlantOptions plant_options(const planning::Scenario* scenario, double rate_hz,
                                  std::uint64_t seed, bool noise, int substeps);

// The plant's own ("true") vehicle, apart from the nominal model the estimator and the
// controller are given (docs/model.md §16.4): `file` when given (--plant-vehicle), else the
// scenario's plant.vehicle, else `nominal`; then, when the scenario's plant.random_vehicle asks,
// drawn around it for `seed`.
model::VehicleParams plant_vehicle(const model::VehicleParams& nominal,
                                   const planning::Scenario* scenario, const std::string& file,
                                   std::uint64_t seed);
// `base` with each spread factor drawn uniformly in [1 - x, 1 + x] from `seed` (reproducible: its
// own generator, the same draw on every machine).
model::VehicleParams perturbed_vehicle(const model::VehicleParams& base,
                                       const planning::VehicleSpread& spread, std::uint64_t seed);

// What the flags of amsys-plant and amsys-sim change in the scenario's plant block: rotor lag
// [up, down] in ms, and a loop delay of N periods split between sensing and actuation in the
// scenario's proportion (half each, the rest on actuation, when the scenario has none).
struct PlantEffectOverrides {
  std::optional<std::array<double, 2>> rotor_lag_ms;
  std::optional<int> loop_delay_periods;
};
void apply_overrides(const PlantEffectOverrides& o, model::PlantOptions& p);

// A command is valid when every entry is finite and inside the physical limits of the vehicle.
bool command_valid(const model::VehicleParams& params, const model::Vec6& u);

class PlantNode {
 public:
  PlantNode(const model::VehicleParams& params, const model::PlantOptions& plant,
            const FailsafeOptions& failsafe);
  // The plant simulates `truth`; its firmware (failsafe) knows `nominal` only.
  PlantNode(const model::VehicleParams& nominal, const model::VehicleParams& truth,
            const model::PlantOptions& plant, const FailsafeOptions& failsafe);

  // A command from the controller, as of `now_s` on the clock step() is given (the plant
  // service passes plant time: in realtime the stamp of the measurement the command answers).
  // Refused and counted if invalid: the last valid command stands. Returns accepted.
  bool on_command(const model::Vec6& u, double now_s);
  // A command from the wire. Lockstep: only the answer to the last measurement is taken (an
  // answer to an earlier one is stale). Realtime: the command is as old as the measurement it
  // answers, in plant time (a stall of this process then does not pass for a late controller);
  // one stamped ahead of plant time answers no measurement of this plant (a controller still
  // answering a previous plant run) and is refused. Realtime, a command is judged by what it
  // answers, never by the writer's own `seq` (which starts again at 0 when a controller
  // restarts): one answering the measurement the last accepted command answered is a duplicate,
  // one answering an earlier measurement or stamped before it is stale (reordered or delayed);
  // both are refused and counted (stale_commands(), duplicate_commands()), never applied.
  enum class CommandVerdict : std::uint8_t { accepted, stale, duplicate, from_future, invalid };
  CommandVerdict on_command(const msg::ActuatorCommand& c, bool lockstep);
  // Lockstep: whether the command answering measurement `seq` has been taken.
  bool answered(std::uint64_t seq) const { return have_answer_ && answered_seq_ == seq; }

  // Fault and payload commands, applied at their plant time (at once when at_ns < 0); refused
  // (counted, returns false) if their values are unusable.
  bool on_fault(const msg::FaultCommand& f);
  bool on_payload(const msg::PayloadEvent& p);

  // One control period. `now_s` is the clock the command times were given in; the failsafe
  // engages when the last valid command is older than the deadline (realtime). In lockstep,
  // pass `use_failsafe = false`: the loop waits for each command instead.
  const model::PlantSample& step(double now_s, bool use_failsafe);

  const model::PlantSample& last() const { return plant_.last(); }
  const model::PlantCore& plant() const { return plant_; }
  msg::FailsafeState failsafe_mode() const { return mode_; }
  const FailsafeState& failsafe_state() const { return failsafe_state_; }
  std::uint64_t refused_commands() const { return refused_; }
  // Realtime: commands refused as stale (reordered or delayed) or as duplicates.
  std::uint64_t stale_commands() const { return stale_; }
  std::uint64_t duplicate_commands() const { return duplicates_; }
  std::uint64_t refused_events() const { return refused_events_; }
  std::uint64_t missed_deadlines() const { return missed_; }
  std::uint64_t failsafe_entries() const { return failsafe_entries_; }
  std::uint32_t last_command_id() const { return last_command_id_; }
  std::uint64_t clip_count() const;
  // True when the applied fault gains, payload or failsafe mode changed in the last step, or a
  // fault or payload command was accepted or a command refused since the step before it (true
  // before the first step): the plant then publishes its fault state at once.
  bool state_changed() const { return changed_; }
  const model::Vec6& applied_command() const { return applied_; }
  const model::VehicleParams& vehicle() const { return params_; }  // the plant's own
  const model::VehicleParams& nominal() const { return nominal_; }
  const FailsafeOptions& failsafe_options() const { return options_; }

  // The plant's fault state as published (applied gains, payload, failsafe, counters).
  msg::PlantFaultState fault_state(std::uint64_t seq) const;

 private:
  void apply_due_events();

  model::VehicleParams params_;   // the plant's own vehicle
  model::VehicleParams nominal_;  // what the firmware's failsafe knows
  model::PlantCore plant_;
  FailsafeOptions options_;
  model::Vec6 last_valid_;
  bool have_command_ = false;
  double last_command_s_ = 0.0;
  msg::FailsafeState mode_ = msg::FailsafeState::normal;
  double missed_since_s_ = 0.0;
  FailsafeState failsafe_state_;
  model::Vec6 hold_u_ = model::Vec6::Zero();      // applied while holding
  model::Vec6 u_filtered_ = model::Vec6::Zero();  // low-passed applied command
  model::Vec6 failsafe_u_ = model::Vec6::Zero();
  double resume_started_s_ = -1.0;
  model::Vec6 applied_ = model::Vec6::Zero();
  std::vector<msg::FaultCommand> pending_clears_;  // reserved at start: no allocation per step
  std::uint64_t refused_ = 0;
  std::uint64_t refused_events_ = 0;
  std::uint64_t missed_ = 0;
  std::uint64_t failsafe_entries_ = 0;
  std::uint32_t last_command_id_ = 0;
  std::uint64_t answered_seq_ = 0;  // measurement_seq of the last accepted command
  std::int64_t answered_stamp_ns_ = 0;
  bool have_answer_ = false;
  std::uint64_t stale_ = 0;
  std::uint64_t duplicates_ = 0;
  bool changed_ = true;
  bool event_received_ = false;
  model::ActuatorGains last_gains_;
  bool last_payload_ = false;
};

// What the plant says of its failsafe, period by period (realtime): holds bridged within the
// grace are routine on a preempted machine, so the first and every 100th are logged (every one is
// counted and published); a safe descent and its end always are.
class FailsafeLog {
 public:
  // After a step at plant time t_s: the line to log for a change of failsafe state, or "".
  std::string after_step(const PlantNode& node, double t_s);

 private:
  msg::FailsafeState last_ = msg::FailsafeState::normal;
  bool hold_logged_ = false;
};

}  // namespace amsys::runtime
