#include "amsys/services/plant_node.hpp"

#include <algorithm>
#include <cmath>

#include "amsys/model/actuators.hpp"
#include "amsys/model/dynamics.hpp"

namespace amsys::services {

model::Vec6 failsafe_command(const model::VehicleParams& nominal, const FailsafeOptions& o,
                             const model::Vec8& q, const model::Vec8& qd,
                             const model::Vec8& q_hold) {
  using namespace model;
  const double m = total_mass(nominal, false);
  const double tilt = std::max(0.5, std::cos(q[kTheta]) * std::cos(q[kPhi]));
  // Vertical speed held at -descent_rate; thrust tilted back to the vertical.
  const double thrust = m * (nominal.g + o.vertical_kv * (-o.descent_rate_mps - qd[kZ])) / tilt;
  const double mx = -o.attitude_kp * q[kPhi] - o.attitude_kd * qd[kPhi];
  const double my = -o.attitude_kp * q[kTheta] - o.attitude_kd * qd[kTheta];
  const double mz = -o.yaw_kd * qd[kPsi];
  // Inverse of N's rows (z, psi, theta, phi) for the + layout of CONTROL.md §1.3.
  const double d = nominal.d;
  const double gamma = nominal.gamma[0];
  Vec6 u;
  u[0] = thrust / 4 - my / (2 * d) + mz / (4 * gamma);
  u[1] = thrust / 4 - mx / (2 * d) - mz / (4 * gamma);
  u[2] = thrust / 4 + my / (2 * d) + mz / (4 * gamma);
  u[3] = thrust / 4 + mx / (2 * d) - mz / (4 * gamma);
  for (int j = 0; j < 2; ++j) {
    const int i = kTheta1 + j;
    u[4 + j] = -o.joint_kp * (q[i] - q_hold[i]) - o.joint_kd * qd[i];
  }
  for (int j = 0; j < 6; ++j) u[j] = std::clamp(u[j], nominal.u_min[j], nominal.u_max[j]);
  return u;
}

bool command_valid(const model::VehicleParams& params, const model::Vec6& u) {
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(u[j]) || u[j] < params.u_min[j] || u[j] > params.u_max[j]) return false;
  }
  return true;
}

PlantNode::PlantNode(const model::VehicleParams& params, const model::PlantOptions& plant,
                     const FailsafeOptions& failsafe)
    : params_(params), plant_(params, plant), options_(failsafe) {
  last_valid_ = model::hover_inputs(params, plant.payload_attached);
  applied_ = last_valid_;
  pending_clears_.reserve(64);
  last_gains_ = plant_.gains_now();
  last_payload_ = plant_.payload_attached();
}

bool PlantNode::on_command(const model::Vec6& u, double now_s) {
  if (!command_valid(params_, u)) {
    ++refused_;
    return false;
  }
  last_valid_ = u;
  have_command_ = true;
  last_command_s_ = now_s;
  return true;
}

bool PlantNode::on_fault(const ScheduledFault& f) {
  const double start_s = f.at_ns < 0 ? plant_.time() : static_cast<double>(f.at_ns) * 1e-9;
  if (f.actuator > 5 || f.action > 2) {
    ++refused_events_;
    return false;
  }
  if (f.action == 0) {
    model::FaultSpec spec;
    spec.actuator = static_cast<model::Actuator>(f.actuator);
    spec.loss = f.loss;
    spec.drag_ratio_gain = f.drag_ratio_gain;
    spec.start_s = start_s;
    spec.ramp_s = static_cast<double>(f.ramp_ns) * 1e-9;
    spec.duration_s = static_cast<double>(f.duration_ns) * 1e-9;
    try {
      plant_.inject_fault(spec);
    } catch (const std::invalid_argument&) {
      ++refused_events_;
      return false;
    }
  } else {
    if (pending_clears_.size() >= pending_clears_.capacity()) {
      ++refused_events_;
      return false;
    }
    ScheduledFault c = f;
    if (c.at_ns < 0) c.at_ns = plant_.time_ns();
    // Kept in time order; applied before the step that starts at or after it (as amsys-sim).
    auto it = std::upper_bound(pending_clears_.begin(), pending_clears_.end(), c,
                               [](const auto& a, const auto& b) { return a.at_ns < b.at_ns; });
    pending_clears_.insert(it, c);
  }
  last_command_id_ = f.command_id;
  changed_ = true;
  return true;
}

bool PlantNode::on_payload(const ScheduledPayload& p) {
  if (p.attach && !(p.mass_kg > 0.0 && p.mass_kg <= 1.0)) {
    ++refused_events_;
    return false;
  }
  const double t = p.at_ns < 0 ? plant_.time() : static_cast<double>(p.at_ns) * 1e-9;
  if (p.attach) {
    plant_.schedule_payload_attach(t, p.mass_kg);
  } else {
    plant_.schedule_payload_release(t);
  }
  last_command_id_ = p.command_id;
  changed_ = true;
  return true;
}

void PlantNode::apply_due_events() {
  const std::int64_t now = plant_.time_ns();
  std::size_t n = 0;
  while (n < pending_clears_.size() && pending_clears_[n].at_ns <= now) {
    const ScheduledFault& c = pending_clears_[n];
    if (c.action == 2) {
      plant_.clear_all_faults();
    } else {
      plant_.clear_fault(static_cast<model::Actuator>(c.actuator));
    }
    ++n;
  }
  if (n > 0) pending_clears_.erase(pending_clears_.begin(), pending_clears_.begin() + n);
}

const model::PlantSample& PlantNode::step(double now_s, bool use_failsafe) {
  apply_due_events();
  const FailsafeMode before = mode_;
  if (use_failsafe && have_command_) {
    const double age = now_s - last_command_s_;
    if (age > options_.command_deadline_s) {
      if (mode_ == FailsafeMode::normal) {
        ++missed_;
        mode_ = FailsafeMode::holding;
        resume_started_s_ = -1.0;
      }
      if (mode_ == FailsafeMode::holding && age > options_.command_deadline_s + options_.grace_s) {
        mode_ = FailsafeMode::safe_descent;
        q_hold_ = plant_.last().q_true;
        ++failsafe_entries_;
      }
    } else if (mode_ != FailsafeMode::normal) {
      // Commands are back: blend from what the failsafe applied, so no input jumps.
      if (mode_ == FailsafeMode::safe_descent) resume_started_s_ = now_s;
      mode_ = FailsafeMode::normal;
    }
  }
  model::Vec6 u = last_valid_;
  if (mode_ == FailsafeMode::safe_descent) {
    failsafe_u_ =
        failsafe_command(params_, options_, plant_.last().q_true, plant_.last().qd_true, q_hold_);
    u = failsafe_u_;
  } else if (resume_started_s_ >= 0.0) {
    const double s = std::clamp((now_s - resume_started_s_) / options_.resume_blend_s, 0.0, 1.0);
    u = (1.0 - s) * failsafe_u_ + s * last_valid_;
    if (s >= 1.0) resume_started_s_ = -1.0;
  }
  applied_ = u;
  const model::PlantSample& y = plant_.step(u);
  changed_ = changed_ || mode_ != before || !(y.gains == last_gains_) ||
             y.payload_attached != last_payload_;
  last_gains_ = y.gains;
  last_payload_ = y.payload_attached;
  return y;
}

std::uint64_t PlantNode::clip_count() const {
  std::uint64_t total = 0;
  for (std::uint64_t c : plant_.last().clip_counts) total += c;
  return total;
}

}  // namespace amsys::services
