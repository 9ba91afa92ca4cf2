#include "amsys/model/plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "amsys/util/time.hpp"

namespace amsys::model {
namespace {

std::int64_t to_ns(double t_s) {
  return util::nanoseconds(t_s);
}

Vec8 noise_or(const std::optional<Vec8>& value, const Vec8& fallback) {
  return value.has_value() ? *value : fallback;
}

}  // namespace

PlantCore::PlantCore(const VehicleParams& params, const PlantOptions& options)
    : params_(params),
      options_(options),
      noise_(noise_or(options.noise_mean, params.noise_mean),
             noise_or(options.noise_std, params.noise_std), options.seed) {
  if (!(options_.dt > 0.0) || !std::isfinite(options_.dt)) {
    throw std::invalid_argument("plant: dt must be positive");
  }
  if (options_.substeps < 1) throw std::invalid_argument("plant: substeps must be at least 1");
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
  sample_.q_measured = options_.noise ? noise_.measure(q_) : q_;
}

const PlantSample& PlantCore::step(const Vec6& u_command, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("plant: dt must be positive");
  if (u_command.allFinite()) {
    last_valid_ = u_command;
  } else {
    ++sample_.rejected_commands;
  }
  sample_.u_commanded = last_valid_;
  const Vec6 u = clip_to_limits(params_, last_valid_, &sample_.clip_counts);
  sample_.u_clipped = u;

  const std::int64_t start_ns = time_ns_;
  const std::int64_t dt_ns = to_ns(dt);
  const int n = options_.substeps;
  const double h = dt / n;
  for (int k = 0; k < n; ++k) {
    const std::int64_t sub_ns = start_ns + (dt_ns * k) / n;
    apply_events(sub_ns);
    // Faults and payload are held over one integration step (zero-order hold, like u).
    const ActuatorGains gains = faults_.gains_at(util::plant_seconds(sub_ns));
    const Vec8 tau = input_matrix(params_, q_, gains) * u;
    const bool payload = payload_;
    auto accel = [&](const Vec8& q, const Vec8& qd, const Vec8& tau_q) {
      return forward_dynamics_tau(params_, q, qd, tau_q, payload);
    };
    // Classical RK4 on (q, q'); B(q) u is re-evaluated at every stage because B depends on q.
    const Vec8 k1v = qd_;
    const Vec8 k1a = accel(q_, qd_, tau);
    const Vec8 q2 = q_ + 0.5 * h * k1v, qd2 = qd_ + 0.5 * h * k1a;
    const Vec8 k2v = qd2;
    const Vec8 k2a = accel(q2, qd2, input_matrix(params_, q2, gains) * u);
    const Vec8 q3 = q_ + 0.5 * h * k2v, qd3 = qd_ + 0.5 * h * k2a;
    const Vec8 k3v = qd3;
    const Vec8 k3a = accel(q3, qd3, input_matrix(params_, q3, gains) * u);
    const Vec8 q4 = q_ + h * k3v, qd4 = qd_ + h * k3a;
    const Vec8 k4v = qd4;
    const Vec8 k4a = accel(q4, qd4, input_matrix(params_, q4, gains) * u);
    q_ += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    qd_ += (h / 6.0) * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
  }
  time_ns_ = start_ns + dt_ns;

  const ActuatorGains gains_end = faults_.gains_at(time());
  sample_.gains = gains_end;
  sample_.u_effective = effective_inputs(u, gains_end);
  sample_.tau = input_matrix(params_, q_, gains_end) * u;
  sample_.payload_attached = payload_;
  ++sample_.seq;
  measure();
  return sample_;
}

}  // namespace amsys::model
