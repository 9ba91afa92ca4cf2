#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amsys/planning/kinematics.hpp"
#include "amsys/planning/planner.hpp"

namespace amsys::util {
class ConfigNode;
}

namespace amsys::planning {

// u = [F1, F2, F3, F4, τm1, τm2]: actuator k drives input k. Names as the fault CLI spells them.
inline constexpr int kActuatorCount = 6;
std::optional<int> actuator_index(
    std::string_view name);  // "rotor1" … "rotor4", "joint1", "joint2"
std::string actuator_name(int index);

// Loss of efficiency of one actuator (docs/model.md §10): the plant applies (1 − loss) times the
// command, reached linearly over `ramp_s` (0: abrupt), held for `duration_s` (infinite: stays).
struct FaultEvent {
  int actuator = 0;
  double loss = 0.0;             // 0…1
  double drag_ratio_gain = 1.0;  // rotors: factor on the drag moment ratio γ
  double ramp_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();
};

enum class EventType { kPayloadAttach, kPayloadRelease, kFault, kFaultClear };

// Something the scenario does to the plant at a given plant time.
struct ScenarioEvent {
  double time_s = 0.0;
  EventType type = EventType::kFault;
  double payload_kg = 0.0;  // kPayloadAttach
  FaultEvent fault;         // kFault
  int clear_actuator = -1;  // kFaultClear: actuator index, −1 = all
  std::string label;        // short human name, e.g. "rotor1 -20%"
};

// Sensor noise on every measured component of q (docs/model.md §12).
struct NoiseSpec {
  bool enabled = true;
  double mean = 1e-3;
  double stddev = 5e-3;
};

// How the plant's vehicle is drawn around its base parameters, per seed: each factor uniform in
// [1 - x, 1 + x] (0: exact). Relative half-widths.
struct VehicleSpread {
  double body_mass = 0.0;
  double link_mass = 0.0;           // both links, one factor each
  double inertia = 0.0;             // body and link inertias, one factor each
  double thrust_coefficient = 0.0;  // Kf, one factor per rotor
  double drag_ratio = 0.0;          // Km / Kf, one factor per rotor
  bool any() const {
    return body_mass > 0 || link_mass > 0 || inertia > 0 || thrust_coefficient > 0 ||
           drag_ratio > 0;
  }
};

// An external force (world frame, N) and torque (body axes, N m) on the body, with its time
// profile: start, 1 - cos rise, hold, 1 - cos fall (a step: rise 0, hold unset).
struct WrenchSpec {
  double start_s = 0.0;
  double rise_s = 0.0;
  double hold_s = std::numeric_limits<double>::infinity();
  double fall_s = 0.0;
  std::array<double, 3> force{};
  std::array<double, 3> torque{};
};

// What the plant does that the controller and the estimator are not told (docs/model.md §16):
// all off by default.
struct PlantEffects {
  std::string vehicle;            // the plant's own vehicle file (resolved); empty: the nominal one
  VehicleSpread random_vehicle;   // drawn per seed around the plant's vehicle
  double rotor_lag_up_s = 0.0;    // first-order lag of rotor thrust while rising
  double rotor_lag_down_s = 0.0;  // ... while falling
  double servo_lag_s = 0.0;
  int sensor_delay_periods = 0;   // the measurement is this many periods old
  int command_delay_periods = 0;  // a command acts this many periods after it arrives
  std::vector<WrenchSpec> wrenches;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string file;  // where it was loaded from (for messages)
  double duration_s = 0.0;
  double control_rate_hz = 1000.0;
  std::uint64_t seed = 1;
  Vec6 initial_zeta = Vec6::Zero();  // hover, θ = φ = 0, q̇ = 0
  NoiseSpec noise;
  PlantEffects plant;
  std::vector<TaskGoal> goals;        // non-decreasing start times
  std::vector<ScenarioEvent> events;  // sorted by time, file order kept for equal times

  double control_period_s() const { return 1.0 / control_rate_hz; }
};

// Reads a scenario file (format: deploy/scenarios/README.md). Throws ConfigError naming the file
// and key of the first problem: unknown or missing key, out-of-range value, unknown actuator, a
// rotation that is not one, goals out of order, an event outside the run.
Scenario load_scenario(const std::string& path);
Scenario parse_scenario(const util::ConfigNode& root);

// Throws ConfigError naming "goals[i]" when a goal's pose has no IK solution for this arm.
void check_reachable(const Scenario& scenario, const ArmGeometry& arm);

}  // namespace amsys::planning
