#include "amsys/model/faults.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace amsys::model {

void validate_fault(const FaultSpec& s) {
  if (index_of(s.actuator) < 0 || index_of(s.actuator) >= kActuatorCount) {
    throw std::invalid_argument("fault: unknown actuator");
  }
  const std::string who = std::string(actuator_name(s.actuator));
  if (!std::isfinite(s.loss) || s.loss < 0.0 || s.loss > 1.0) {
    throw std::invalid_argument("fault on " + who + ": loss must be in [0, 1]");
  }
  if (!std::isfinite(s.drag_ratio_gain) || !(s.drag_ratio_gain > 0.0)) {
    throw std::invalid_argument("fault on " + who + ": drag_ratio_gain must be positive");
  }
  if (!is_rotor(s.actuator) && s.drag_ratio_gain != 1.0) {
    throw std::invalid_argument("fault on " + who + ": a servo has no drag ratio");
  }
  if (!std::isfinite(s.start_s) || !std::isfinite(s.ramp_s) || !std::isfinite(s.duration_s) ||
      s.ramp_s < 0.0 || s.duration_s < 0.0) {
    throw std::invalid_argument("fault on " + who +
                                ": start_s must be finite, ramp_s and duration_s not negative");
  }
}

void FaultSchedule::evaluate(const Slot& slot, double t, double& efficiency, double& drag) {
  efficiency = 1.0;
  drag = 1.0;
  if (!slot.set) return;
  const FaultSpec& s = slot.spec;
  if (t < s.start_s) {
    // Not started: what the replaced fault gave at this fault's start.
    efficiency = slot.from_efficiency;
    drag = slot.from_drag;
    return;
  }
  if (s.duration_s > 0.0 && t >= s.start_s + s.duration_s) return;  // over: nominal again
  const double progress = s.ramp_s > 0.0 ? std::clamp((t - s.start_s) / s.ramp_s, 0.0, 1.0) : 1.0;
  efficiency = slot.from_efficiency + progress * ((1.0 - s.loss) - slot.from_efficiency);
  drag = slot.from_drag + progress * (s.drag_ratio_gain - slot.from_drag);
}

void FaultSchedule::inject(const FaultSpec& spec) {
  validate_fault(spec);
  Slot& slot = slots_[index(spec.actuator)];
  double from_eff = 1.0, from_drag = 1.0;
  evaluate(slot, spec.start_s, from_eff, from_drag);
  slot.set = true;
  slot.spec = spec;
  slot.from_efficiency = from_eff;
  slot.from_drag = from_drag;
}

void FaultSchedule::clear(Actuator a) {
  slots_[index(a)] = Slot{};
}

void FaultSchedule::clear_all() {
  slots_.fill(Slot{});
}

ActuatorGains FaultSchedule::gains_at(double t) const {
  ActuatorGains g;
  for (std::size_t j = 0; j < 4; ++j)
    evaluate(slots_[j], t, g.thrust_efficiency[j], g.drag_ratio_gain[j]);
  for (std::size_t j = 0; j < 2; ++j) {
    double unused = 1.0;
    evaluate(slots_[4 + j], t, g.torque_efficiency[j], unused);
  }
  return g;
}

}  // namespace amsys::model
