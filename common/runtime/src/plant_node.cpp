#include "amsys/runtime/plant_node.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "amsys/model/actuators.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/runtime/refusals.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

namespace {

// The + layout (docs/model.md, "7.1 N and the rotor layout") under the nominal allocation: rotor j
// at angle -90 j degrees; [T, m_x, m_y, m_z] = [sum F, d (F4 - F2), d (F3 - F1), gamma (F1 - F2 +
// F3 - F4)].
model::Vec6 rotor_inverse(const model::VehicleParams& nominal, double thrust, double mx, double my,
                          double mz) {
  const double d = nominal.d;
  const double gamma = nominal.gamma[0];
  model::Vec6 u = model::Vec6::Zero();
  u[0] = thrust / 4 - my / (2 * d) + mz / (4 * gamma);
  u[1] = thrust / 4 - mx / (2 * d) - mz / (4 * gamma);
  u[2] = thrust / 4 + my / (2 * d) + mz / (4 * gamma);
  u[3] = thrust / 4 + mx / (2 * d) - mz / (4 * gamma);
  return u;
}

double tilt_factor(const model::Vec8& q) {
  return std::max(0.5, std::cos(q[model::kTheta]) * std::cos(q[model::kPhi]));
}

}  // namespace

FailsafeState failsafe_start(const model::VehicleParams& nominal, const FailsafeOptions& o,
                             const model::Vec8& q, const model::Vec6& u_last) {
  // u_last: the low-passed command of the normal mode (PlantNode), the trim to start from.
  using namespace model;
  FailsafeState s;
  s.q_hold = q;
  const double d = nominal.d;
  const double gamma = nominal.gamma[0];
  const double weight = total_mass(nominal, false) * nominal.g;
  const double thrust = u_last[0] + u_last[1] + u_last[2] + u_last[3];
  const double tmax = o.thrust_trim_max * weight;
  const double mmax = o.moment_trim_max;
  s.vertical_trim = std::clamp(thrust * tilt_factor(q) - weight, -tmax, tmax);
  s.roll_trim = std::clamp(d * (u_last[3] - u_last[1]), -mmax, mmax);
  s.pitch_trim = std::clamp(d * (u_last[2] - u_last[0]), -mmax, mmax);
  s.yaw_trim = std::clamp(gamma * (u_last[0] - u_last[1] + u_last[2] - u_last[3]), -mmax, mmax);
  s.joint_trim = {u_last[4], u_last[5]};
  return s;
}

model::Vec6 failsafe_command(const model::VehicleParams& nominal, const FailsafeOptions& o,
                             const model::Vec8& q, const model::Vec8& qd, double dt,
                             FailsafeState& s) {
  using namespace model;
  const double m = total_mass(nominal, false);
  const double weight = m * nominal.g;
  // Vertical speed held at -descent_rate; thrust tilted back to the vertical.
  const double ev = -o.descent_rate_mps - qd[kZ];
  const double thrust = (weight + s.vertical_trim + m * o.vertical_kv * ev) / tilt_factor(q);
  const double mx = s.roll_trim - o.attitude_kp * q[kPhi] - o.attitude_kd * qd[kPhi];
  const double my = s.pitch_trim - o.attitude_kp * q[kTheta] - o.attitude_kd * qd[kTheta];
  const double mz = s.yaw_trim - o.yaw_kd * qd[kPsi];
  Vec6 u = rotor_inverse(nominal, thrust, mx, my, mz);
  for (int j = 0; j < 2; ++j) {
    const int i = kTheta1 + j;
    u[4 + j] = s.joint_trim[static_cast<std::size_t>(j)] - o.joint_kp * (q[i] - s.q_hold[i]) -
               o.joint_kd * qd[i];
  }
  for (int j = 0; j < 6; ++j) u[j] = std::clamp(u[j], nominal.u_min[j], nominal.u_max[j]);
  // Integral terms, bounded (anti-windup).
  const double tmax = o.thrust_trim_max * weight;
  const double mmax = o.moment_trim_max;
  s.vertical_trim = std::clamp(s.vertical_trim + dt * m * o.vertical_ki * ev, -tmax, tmax);
  s.roll_trim = std::clamp(s.roll_trim - dt * o.attitude_ki * q[kPhi], -mmax, mmax);
  s.pitch_trim = std::clamp(s.pitch_trim - dt * o.attitude_ki * q[kTheta], -mmax, mmax);
  return u;
}

namespace {

// Rotors whose Kf is not the nominal one make that much more or less thrust than asked for.
model::PlantOptions true_rotors(model::PlantOptions p, const model::VehicleParams& truth,
                                const model::VehicleParams& nominal) {
  for (std::size_t j = 0; j < 4; ++j) p.thrust_scale[j] *= truth.kf[j] / nominal.kf[j];
  return p;
}

}  // namespace

model::PlantOptions plant_options(const planning::Scenario* scenario, double rate_hz,
                                  std::uint64_t seed, bool noise, int substeps) {
  model::PlantOptions p;
  p.dt = 1.0 / rate_hz;
  p.substeps = std::max(1, substeps);
  p.seed = seed;
  p.noise = noise && (scenario == nullptr || scenario->noise.enabled);
  if (scenario != nullptr) {
    p.noise_mean = model::Vec8::Constant(scenario->noise.mean);
    p.noise_std = model::Vec8::Constant(scenario->noise.stddev);
    p.q0 = q_of_zeta(scenario->initial_zeta);
    const planning::PlantEffects& e = scenario->plant;
    p.lag.rotor_up_s = e.rotor_lag_up_s;
    p.lag.rotor_down_s = e.rotor_lag_down_s;
    p.lag.servo_s = e.servo_lag_s;
    p.sensor_delay_steps = e.sensor_delay_periods;
    p.command_delay_steps = e.command_delay_periods;
    for (const planning::WrenchSpec& w : e.wrenches) {
      model::ExternalWrench x;
      x.start_s = w.start_s;
      x.rise_s = w.rise_s;
      x.hold_s = w.hold_s;
      x.fall_s = w.fall_s;
      x.force_world = model::Vec3(w.force[0], w.force[1], w.force[2]);
      x.torque_body = model::Vec3(w.torque[0], w.torque[1], w.torque[2]);
      p.wrenches.push_back(x);
    }
  }
  return p;
}

void apply_overrides(const PlantEffectOverrides& o, model::PlantOptions& p) {
  if (o.rotor_lag_ms) {
    p.lag.rotor_up_s = (*o.rotor_lag_ms)[0] * 1e-3;
    p.lag.rotor_down_s = (*o.rotor_lag_ms)[1] * 1e-3;
  }
  if (o.loop_delay_periods) {
    const int n = *o.loop_delay_periods;
    const int s = p.sensor_delay_steps, c = p.command_delay_steps;
    const int sensing = s + c > 0 ? static_cast<int>(std::lround(double(n) * s / (s + c))) : n / 2;
    p.sensor_delay_steps = sensing;
    p.command_delay_steps = n - sensing;
  }
}

namespace {

// Uniform in [0, 1) from the top 53 bits: the same on every standard library.
double unit_draw(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

model::VehicleParams perturbed_vehicle(const model::VehicleParams& base,
                                       const planning::VehicleSpread& spread, std::uint64_t seed) {
  // Its own stream: the vehicle drawn for a seed does not depend on the noise drawn with it.
  std::mt19937_64 rng(seed ^ 0x76656869636c6500ULL);
  const auto factor = [&](double half_width) {
    const double r = unit_draw(rng);  // drawn even at 0, so each entry keeps its place
    return 1.0 + half_width * (2.0 * r - 1.0);
  };
  model::VehicleParams v = base;
  v.body_mass *= factor(spread.body_mass);
  v.link1_mass *= factor(spread.link_mass);
  v.link2_mass *= factor(spread.link_mass);
  v.body_inertia *= factor(spread.inertia);
  v.link1_inertia *= factor(spread.inertia);
  v.link2_inertia *= factor(spread.inertia);
  for (std::size_t j = 0; j < 4; ++j) {
    const double kf = factor(spread.thrust_coefficient);
    const double ratio = factor(spread.drag_ratio);
    v.kf[j] *= kf;
    v.km[j] *= kf * ratio;
  }
  v.source = base.source + " (drawn for seed " + std::to_string(seed) + ")";
  model::finalize_vehicle_params(v);
  return v;
}

model::VehicleParams plant_vehicle(const model::VehicleParams& nominal,
                                   const planning::Scenario* scenario, const std::string& file,
                                   std::uint64_t seed) {
  model::VehicleParams base = nominal;
  if (!file.empty()) {
    base = model::load_vehicle_params(file);
  } else if (scenario != nullptr && !scenario->plant.vehicle.empty()) {
    base = model::load_vehicle_params(scenario->plant.vehicle);
  }
  if (scenario != nullptr && scenario->plant.random_vehicle.any()) {
    return perturbed_vehicle(base, scenario->plant.random_vehicle, seed);
  }
  return base;
}

bool command_valid(const model::VehicleParams& params, const model::Vec6& u) {
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(u[j]) || u[j] < params.u_min[j] || u[j] > params.u_max[j]) return false;
  }
  return true;
}

PlantNode::PlantNode(const model::VehicleParams& params, const model::PlantOptions& plant,
                     const FailsafeOptions& failsafe)
    : PlantNode(params, params, plant, failsafe) {}

PlantNode::PlantNode(const model::VehicleParams& nominal, const model::VehicleParams& truth,
                     const model::PlantOptions& plant, const FailsafeOptions& failsafe)
    : params_(truth),
      nominal_(nominal),
      plant_(truth, true_rotors(plant, truth, nominal)),
      options_(failsafe) {
  last_valid_ = model::hover_inputs(params_, plant.payload_attached);
  applied_ = last_valid_;
  u_filtered_ = last_valid_;
  pending_clears_.reserve(64);
  last_gains_ = plant_.gains_now();
  last_payload_ = plant_.payload_attached();
}

bool PlantNode::on_command(const model::Vec6& u, double now_s) {
  if (!command_valid(params_, u)) {
    ++refused_;
    event_received_ = true;  // reported with the next fault-state sample
    return false;
  }
  last_valid_ = u;
  last_command_s_ = have_command_ ? std::max(last_command_s_, now_s) : now_s;  // reordered: keep
  have_command_ = true;
  return true;
}

PlantNode::CommandVerdict PlantNode::on_command(const msg::ActuatorCommand& c, bool lockstep) {
  if (lockstep && c.measurement_seq != plant_.last().seq) return CommandVerdict::stale;
  if (!lockstep) {
    // Bad values first: refused as such whatever they answer.
    if (!command_valid(params_, to_vector<6>(c.u))) {
      ++refused_;
      event_received_ = true;
      return CommandVerdict::invalid;
    }
    // Ahead of plant time, or answering a measurement not published yet: it answers no
    // measurement of this plant, and taken it would make every real command look stale.
    if (c.stamp_ns > plant_.time_ns() || c.measurement_seq > plant_.last().seq) {
      return CommandVerdict::from_future;
    }
    if (have_answer_ && c.measurement_seq == answered_seq_) {
      ++duplicates_;
      return CommandVerdict::duplicate;
    }
    if (have_answer_ && (c.measurement_seq < answered_seq_ || c.stamp_ns < answered_stamp_ns_)) {
      ++stale_;
      return CommandVerdict::stale;
    }
  }
  const double now = lockstep ? plant_.time() : util::plant_seconds(c.stamp_ns);
  if (!on_command(to_vector<6>(c.u), now)) return CommandVerdict::invalid;
  answered_seq_ = c.measurement_seq;
  answered_stamp_ns_ = c.stamp_ns;
  have_answer_ = true;
  return CommandVerdict::accepted;
}

bool PlantNode::on_fault(const msg::FaultCommand& f) {
  using msg::FaultAction;
  if (f.actuator > 5 || f.action > static_cast<std::uint8_t>(FaultAction::clear_all)) {
    ++refused_events_;
    return false;
  }
  if (f.action == static_cast<std::uint8_t>(FaultAction::inject)) {
    try {
      plant_.inject_fault(fault_spec(f, plant_.time()));
    } catch (const std::invalid_argument&) {
      ++refused_events_;
      return false;
    }
  } else {
    if (pending_clears_.size() >= pending_clears_.capacity()) {
      ++refused_events_;
      return false;
    }
    msg::FaultCommand c = f;
    if (c.at_ns < 0) c.at_ns = plant_.time_ns();
    // Kept in time order; applied before the step that starts at or after it.
    auto it = std::upper_bound(pending_clears_.begin(), pending_clears_.end(), c,
                               [](const auto& a, const auto& b) { return a.at_ns < b.at_ns; });
    pending_clears_.insert(it, c);
  }
  last_command_id_ = f.command_id;
  event_received_ = true;
  return true;
}

bool PlantNode::on_payload(const msg::PayloadEvent& p) {
  const bool attach = p.action == static_cast<std::uint8_t>(msg::PayloadAction::attach);
  if (attach && !(p.mass_kg > 0.0 && p.mass_kg <= 1.0)) {
    ++refused_events_;
    return false;
  }
  const double t = p.at_ns < 0 ? plant_.time() : util::seconds(p.at_ns);
  if (attach) {
    plant_.schedule_payload_attach(t, p.mass_kg);
  } else {
    plant_.schedule_payload_release(t);
  }
  last_command_id_ = p.command_id;
  event_received_ = true;
  return true;
}

void PlantNode::apply_due_events() {
  const std::int64_t now = plant_.time_ns();
  std::size_t n = 0;
  while (n < pending_clears_.size() && pending_clears_[n].at_ns <= now) {
    const msg::FaultCommand& c = pending_clears_[n];
    if (c.action == static_cast<std::uint8_t>(msg::FaultAction::clear_all)) {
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
  const msg::FailsafeState before = mode_;
  if (use_failsafe && have_command_) {
    // In plant time the age is a whole number of periods: compare at 1 ns below, so that the
    // rounding of nanoseconds to seconds does not decide whether the deadline has come.
    const double age = now_s - last_command_s_ + 1e-9;
    if (age >= options_.command_deadline_s) {
      if (mode_ == msg::FailsafeState::normal) {
        ++missed_;
        mode_ = msg::FailsafeState::holding;
        // Hold what was applied last: the last valid command, or the blend if the commands
        // stopped again while coming back from a safe descent (no jump either way).
        hold_u_ = applied_;
        resume_started_s_ = -1.0;
      }
      if (mode_ == msg::FailsafeState::holding &&
          age >= options_.command_deadline_s + options_.grace_s) {
        mode_ = msg::FailsafeState::safe_descent;
        failsafe_state_ = failsafe_start(nominal_, options_, plant_.last().q_true, u_filtered_);
        ++failsafe_entries_;
      }
    } else if (mode_ != msg::FailsafeState::normal) {
      // Commands are back: blend from what the failsafe applied, so no input jumps.
      if (mode_ == msg::FailsafeState::safe_descent) resume_started_s_ = now_s;
      mode_ = msg::FailsafeState::normal;
    }
  }
  model::Vec6 u = last_valid_;
  if (mode_ == msg::FailsafeState::holding) {
    u = hold_u_;
  } else if (mode_ == msg::FailsafeState::safe_descent) {
    failsafe_u_ = failsafe_command(nominal_, options_, plant_.last().q_true, plant_.last().qd_true,
                                   plant_.options().dt, failsafe_state_);
    u = failsafe_u_;
  } else if (resume_started_s_ >= 0.0) {
    const double s = std::clamp((now_s - resume_started_s_) / options_.resume_blend_s, 0.0, 1.0);
    u = (1.0 - s) * failsafe_u_ + s * last_valid_;
    if (s >= 1.0) resume_started_s_ = -1.0;
  }
  applied_ = u;
  // What the vehicle has been flying on, without the controller's step-to-step noise.
  const double a = std::clamp(plant_.options().dt / options_.trim_filter_s, 0.0, 1.0);
  u_filtered_ += a * (u - u_filtered_);
  const model::PlantSample& y = plant_.step(u);
  changed_ = event_received_ || mode_ != before || !(y.gains == last_gains_) ||
             y.payload_attached != last_payload_;
  event_received_ = false;
  last_gains_ = y.gains;
  last_payload_ = y.payload_attached;
  return y;
}

std::uint64_t PlantNode::clip_count() const {
  std::uint64_t total = 0;
  for (std::uint64_t c : plant_.last().clip_counts) total += c;
  return total;
}

msg::PlantFaultState PlantNode::fault_state(std::uint64_t seq) const {
  const model::PlantSample& y = plant_.last();
  msg::PlantFaultState s{};
  s.seq = seq;
  s.stamp_ns = y.stamp_ns;
  s.thrust_efficiency = y.gains.thrust_efficiency;
  s.drag_ratio_gain = y.gains.drag_ratio_gain;
  s.torque_efficiency = y.gains.torque_efficiency;
  s.payload_attached = y.payload_attached;
  s.payload_mass_kg = y.payload_attached ? plant_.payload_mass() : 0.0;
  s.failsafe = static_cast<std::uint8_t>(mode_);
  s.last_command_id = last_command_id_;
  s.refused_commands = static_cast<std::uint32_t>(refused_);
  s.missed_deadlines = static_cast<std::uint32_t>(missed_);
  s.clip_count = static_cast<std::uint32_t>(clip_count());
  s.stale_commands = static_cast<std::uint32_t>(stale_ + duplicates_);
  s.refused_events = static_cast<std::uint32_t>(refused_events_);
  return s;
}

std::string FailsafeLog::after_step(const PlantNode& node, double t_s) {
  using msg::FailsafeState;
  const FailsafeState mode = node.failsafe_mode();
  if (mode == last_) return {};
  const FailsafeState was = last_;
  last_ = mode;
  if (mode == FailsafeState::holding) {
    const std::uint64_t holds = node.missed_deadlines();
    hold_logged_ = worth_logging(holds);
    if (!hold_logged_) return {};
    return fmt::format(
        "command deadline missed at t={:.3f} s: holding the last valid command (holds so far: {})",
        t_s, holds);
  }
  if (mode == FailsafeState::safe_descent) {
    const FailsafeOptions& o = node.failsafe_options();
    return fmt::format("no valid command for {:.0f} ms at t={:.3f} s: failsafe safe descent",
                       1e3 * (o.command_deadline_s + o.grace_s), t_s);
  }
  if (was == FailsafeState::safe_descent) {
    return fmt::format("commands are back at t={:.3f} s: leaving the safe descent", t_s);
  }
  if (hold_logged_) return fmt::format("commands are back at t={:.3f} s: hold ended", t_s);
  return {};
}

}  // namespace amsys::runtime
