#include "amsys/model/plant.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "amsys/model/kinematics.hpp"
#include "amsys/util/time.hpp"

namespace amsys::model {
namespace {

std::int64_t to_ns(double t_s) {
  return util::nanoseconds(t_s);
}

Vec8 noise_or(const std::optional<Vec8>& value, const Vec8& fallback) {
  return value.has_value() ? *value : fallback;
}

bool non_negative(double x) {
  return std::isfinite(x) && x >= 0.0;
}

// 1 - cos ramp from 0 to 1 over [0, length].
double ramp(double t, double length) {
  if (t >= length) return 1.0;
  if (t <= 0.0) return 0.0;
  return 0.5 * (1.0 - std::cos(std::numbers::pi * t / length));
}

void check_unmodelled(const PlantOptions& o) {
  if (!non_negative(o.lag.rotor_up_s) || !non_negative(o.lag.rotor_down_s) ||
      !non_negative(o.lag.servo_s)) {
    throw std::invalid_argument("plant: actuator lag time constants must be finite, not negative");
  }
  constexpr int kMaxDelay = 1000;
  if (o.sensor_delay_steps < 0 || o.sensor_delay_steps > kMaxDelay || o.command_delay_steps < 0 ||
      o.command_delay_steps > kMaxDelay) {
    throw std::invalid_argument("plant: delays must be 0 to 1000 steps");
  }
  for (const double s : o.thrust_scale) {
    if (!(s > 0.0) || !std::isfinite(s))
      throw std::invalid_argument("plant: thrust scale must be positive");
  }
  for (const ExternalWrench& w : o.wrenches) {
    if (!std::isfinite(w.start_s) || !non_negative(w.rise_s) || !non_negative(w.fall_s) ||
        std::isnan(w.hold_s) || w.hold_s < 0.0 || !w.force_world.allFinite() ||
        !w.torque_body.allFinite()) {
      throw std::invalid_argument(
          "plant: an external wrench needs finite values and non-negative durations");
    }
  }
}

// One exact step of dy/dt = (u - y) / tau.
double lag_step(double y, double u, double tau, double dt) {
  if (!(tau > 0.0)) return u;
  return y + (u - y) * (1.0 - std::exp(-dt / tau));
}

}  // namespace

double ExternalWrench::shape(double t_s) const {
  const double t = t_s - start_s;
  if (t < 0.0) return 0.0;
  if (t < rise_s) return ramp(t, rise_s);
  const double after_hold = t - rise_s - hold_s;  // -inf .. : in the hold while negative
  if (after_hold < 0.0) return 1.0;
  if (after_hold < fall_s) return 1.0 - ramp(after_hold, fall_s);
  return 0.0;
}

Vec8 wrench_generalized_force(const Vec8& q, const Vec3& force_world, const Vec3& torque_body) {
  Vec8 tau = Vec8::Zero();
  tau.head<3>() = force_world;
  tau.segment<3>(kPsi) = euler_rate_map_body(q).transpose() * torque_body;
  return tau;
}

PlantCore::PlantCore(const VehicleParams& params, const PlantOptions& options)
    : params_(params),
      constants_(dynamics_constants(params)),
      options_(options),
      noise_(noise_or(options.noise_mean, params.noise_mean),
             noise_or(options.noise_std, params.noise_std), options.seed) {
  if (!(options_.dt > 0.0) || !std::isfinite(options_.dt)) {
    throw std::invalid_argument("plant: dt must be positive");
  }
  if (options_.substeps < 1) throw std::invalid_argument("plant: substeps must be at least 1");
  check_unmodelled(options_);
  command_line_.resize(static_cast<std::size_t>(options_.command_delay_steps));
  sensor_line_.resize(static_cast<std::size_t>(options_.sensor_delay_steps));
  if (!noise_.std_dev().allFinite() || (noise_.std_dev().array() < 0.0).any() ||
      !noise_.mean().allFinite()) {
    throw std::invalid_argument("plant: noise mean must be finite and std not negative");
  }
  reset(options_.q0, options_.qd0);
}

void PlantCore::reset(const Vec8& q0, const Vec8& qd0) {
  if (!q0.allFinite() || !qd0.allFinite()) throw std::invalid_argument("plant: non-finite state");
  q_ = q0;
  qd_ = qd0;
  time_ns_ = 0;
  payload_ = options_.payload_attached;
  faults_.clear_all();
  attach_at_ns_.reset();
  release_at_ns_.reset();
  noise_.reseed(options_.seed);
  last_valid_ = hover_inputs(params_, payload_);
  for (Vec6& u : command_line_) u = last_valid_;
  command_head_ = 0;
  sensor_head_ = 0;
  sensor_primed_ = false;
  actuator_state_ = clip_to_limits(params_, last_valid_);
  sample_ = PlantSample{};
  sample_.u_commanded = last_valid_;
  sample_.u_clipped = clip_to_limits(params_, last_valid_);
  sample_.u_effective = effective_inputs(sample_.u_clipped, faults_.gains_at(0.0));
  sample_.tau = input_matrix(params_, q_) * sample_.u_clipped;
  sample_.payload_attached = payload_;
  measure();
}

void PlantCore::attach_payload(double mass_kg) {
  if (!std::isfinite(mass_kg) || mass_kg < 0.0) {
    throw std::invalid_argument("plant: payload mass must not be negative");
  }
  params_.payload_mass = mass_kg;
  constants_ = dynamics_constants(params_);
  payload_ = true;
}

void PlantCore::schedule_payload_attach(double t_s, double mass_kg) {
  if (!std::isfinite(t_s) || !std::isfinite(mass_kg) || mass_kg < 0.0) {
    throw std::invalid_argument("plant: bad payload attach event");
  }
  attach_at_ns_ = to_ns(t_s);
  attach_mass_ = mass_kg;
}

void PlantCore::schedule_payload_release(double t_s) {
  if (!std::isfinite(t_s)) throw std::invalid_argument("plant: bad payload release time");
  release_at_ns_ = to_ns(t_s);
}

void PlantCore::apply_events(std::int64_t t_ns) {
  // Attach before release so that a release scheduled for the same instant wins.
  if (attach_at_ns_ && t_ns >= *attach_at_ns_) {
    attach_payload(attach_mass_);
    attach_at_ns_.reset();
  }
  if (release_at_ns_ && t_ns >= *release_at_ns_) {
    release_payload();
    release_at_ns_.reset();
  }
}

void PlantCore::measure() {
  sample_.t = time();
  sample_.stamp_ns = time_ns_;
  sample_.q_true = q_;
  sample_.qd_true = qd_;
  Vec8 m = options_.noise ? noise_.measure(q_) : q_;
  if (!sensor_line_.empty()) {
    if (!sensor_primed_) {
      // Before its first N samples have come through, the sensor gives the initial one.
      for (Vec8& s : sensor_line_) s = m;
      sensor_primed_ = true;
    } else {
      std::swap(m, sensor_line_[sensor_head_]);
      sensor_head_ = (sensor_head_ + 1) % sensor_line_.size();
    }
  }
  sample_.q_measured = m;
}

Vec6 PlantCore::actuate(const Vec6& u, double dt) {
  const ActuatorLag& lag = options_.lag;
  for (int j = 0; j < 4; ++j) {
    const double tau = u[j] > actuator_state_[j] ? lag.rotor_up_s : lag.rotor_down_s;
    actuator_state_[j] = lag_step(actuator_state_[j], u[j], tau, dt);
  }
  for (int j = 4; j < 6; ++j) {
    actuator_state_[j] = lag_step(actuator_state_[j], u[j], lag.servo_s, dt);
  }
  return actuator_state_;
}

void PlantCore::wrench_sum(double t_s, Vec3& force_world, Vec3& torque_body) const {
  force_world.setZero();
  torque_body.setZero();
  for (const ExternalWrench& w : options_.wrenches) {
    const double s = w.shape(t_s);
    force_world += s * w.force_world;
    torque_body += s * w.torque_body;
  }
}

Vec8 PlantCore::external_force(const Vec8& q, double t_s) const {
  Vec3 f, m;
  wrench_sum(t_s, f, m);
  return wrench_generalized_force(q, f, m);
}

const PlantSample& PlantCore::step(const Vec6& u_command, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("plant: dt must be positive");
  if (u_command.allFinite()) {
    last_valid_ = u_command;
  } else {
    ++sample_.rejected_commands;
  }
  sample_.u_commanded = last_valid_;
  Vec6 given = last_valid_;
  if (!command_line_.empty()) {  // transport delay: what was given N steps ago acts now
    std::swap(given, command_line_[command_head_]);
    command_head_ = (command_head_ + 1) % command_line_.size();
  }
  for (int j = 0; j < 4; ++j) given[j] *= options_.thrust_scale[static_cast<std::size_t>(j)];
  const Vec6 clipped = clip_to_limits(params_, given, &sample_.clip_counts);
  const Vec6 u = options_.lag.any() ? actuate(clipped, dt) : clipped;
  sample_.u_clipped = u;
  const bool external = !options_.wrenches.empty();

  const std::int64_t start_ns = time_ns_;
  const std::int64_t dt_ns = to_ns(dt);
  const int n = options_.substeps;
  const double h = dt / n;
  for (int k = 0; k < n; ++k) {
    const std::int64_t sub_ns = start_ns + (dt_ns * k) / n;
    apply_events(sub_ns);
    // Faults and payload are held over one integration step (zero-order hold, like u).
    const ActuatorGains gains = faults_.gains_at(util::plant_seconds(sub_ns));
    // The wrench's size is held over one integration step too; its torque's map is not.
    Vec3 f_ext = Vec3::Zero();
    Vec3 m_ext = Vec3::Zero();
    if (external) wrench_sum(util::plant_seconds(sub_ns), f_ext, m_ext);
    // B(q) u = H(q) N u: N u is held with u and the gains, H(q) is re-evaluated at every stage
    // (inside forward_dynamics_nu, with the stage's own sines and cosines).
    const Vec8 n_u = input_matrix_n(params_, gains) * u;
    const bool payload = payload_;
    auto accel = [&](const Vec8& q, const Vec8& qd) {
      return forward_dynamics_nu(constants_, q, qd, n_u, f_ext, m_ext, payload);
    };
    // Classical RK4 on (q, q').
    const Vec8 k1v = qd_;
    const Vec8 k1a = accel(q_, qd_);
    const Vec8 q2 = q_ + 0.5 * h * k1v, qd2 = qd_ + 0.5 * h * k1a;
    const Vec8 k2v = qd2;
    const Vec8 k2a = accel(q2, qd2);
    const Vec8 q3 = q_ + 0.5 * h * k2v, qd3 = qd_ + 0.5 * h * k2a;
    const Vec8 k3v = qd3;
    const Vec8 k3a = accel(q3, qd3);
    const Vec8 q4 = q_ + h * k3v, qd4 = qd_ + h * k3a;
    const Vec8 k4v = qd4;
    const Vec8 k4a = accel(q4, qd4);
    q_ += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    qd_ += (h / 6.0) * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
  }
  time_ns_ = start_ns + dt_ns;

  const ActuatorGains gains_end = faults_.gains_at(time());
  sample_.gains = gains_end;
  sample_.u_effective = effective_inputs(u, gains_end);
  sample_.tau = input_matrix(params_, q_, gains_end) * u;
  sample_.tau_ext = external ? external_force(q_, time()) : Vec8::Zero();
  sample_.payload_attached = payload_;
  ++sample_.seq;
  measure();
  return sample_;
}

}  // namespace amsys::model
