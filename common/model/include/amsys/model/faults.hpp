#pragma once

#include <array>

#include "amsys/model/actuators.hpp"

namespace amsys::model {

// One actuator fault: from start_s the actuator's efficiency falls by `loss` (0..1) - thrust
// efficiency for a rotor, torque-constant efficiency for a servo - and a rotor's drag ratio
// gamma is multiplied by drag_ratio_gain. The change is abrupt (ramp_s = 0) or linear over ramp_s.
// With duration_s > 0 the actuator returns to nominal at start_s + duration_s.
struct FaultSpec {
  Actuator actuator = Actuator::rotor1;
  double loss = 0.0;             // 0.3: F_applied = 0.7 F_commanded
  double drag_ratio_gain = 1.0;  // rotors only; must stay 1 for a servo
  double start_s = 0.0;
  double ramp_s = 0.0;
  double duration_s = 0.0;  // 0: stays until cleared
};

// Throws std::invalid_argument with a one-line reason if `spec` is not usable.
void validate_fault(const FaultSpec& spec);

// The actuator faults in effect, as a function of time. One fault per actuator: injecting a new
// one replaces the old, and a ramp starts from whatever the old one gave at the new start time.
// Faults on different actuators act together. Fixed-size storage: no allocation.
class FaultSchedule {
 public:
  void inject(const FaultSpec& spec);  // validates first
  void clear(Actuator actuator);       // back to nominal at once
  void clear_all();

  ActuatorGains gains_at(double t_s) const;
  bool has_fault(Actuator actuator) const { return slots_[index(actuator)].set; }
  const FaultSpec& fault(Actuator actuator) const { return slots_[index(actuator)].spec; }

 private:
  struct Slot {
    bool set = false;
    FaultSpec spec;
    double from_efficiency = 1.0;  // value at spec.start_s before this fault
    double from_drag = 1.0;
  };
  static std::size_t index(Actuator a) { return static_cast<std::size_t>(index_of(a)); }
  // Efficiency and drag-ratio gain the slot gives at t (1, 1 when unset or not yet started).
  static void evaluate(const Slot& slot, double t_s, double& efficiency, double& drag);
  std::array<Slot, kActuatorCount> slots_{};
};

}  // namespace amsys::model
