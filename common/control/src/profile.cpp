#include "amsys/control/profile.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

namespace amsys::control {

namespace {

constexpr const char* kAxisNames[kAxisCount] = {"x",     "y",   "z",      "psi",
                                                "theta", "phi", "theta1", "theta2"};

model::Vec8 vec8(const util::ConfigNode& n, const std::string& key) {
  const std::array<double, 8> a = n.fixed_numbers<8>(key);
  model::Vec8 v;
  for (int i = 0; i < 8; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}

model::Vec6 vec6(const util::ConfigNode& n, const std::string& key) {
  const std::array<double, 6> a = n.fixed_numbers<6>(key);
  model::Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}

model::Vec8 positive_vec8(const util::ConfigNode& n, const std::string& key, bool allow_zero) {
  const model::Vec8 v = vec8(n, key);
  for (int i = 0; i < 8; ++i) {
    if (allow_zero ? v(i) < 0.0 : !(v(i) > 0.0)) {
      n.fail(key, std::string("element ") + std::to_string(i) + " (" + kAxisNames[i] +
                      ") must be " + (allow_zero ? "non-negative" : "positive"));
    }
  }
  return v;
}

AxisTuning parse_axis(const util::ConfigNode& a) {
  a.only_keys({"mn", "dob", "pole", "terms", "horizon", "alpha", "beta"});
  AxisTuning t;
  t.nominal_inertia = a.positive("mn");
  t.dob_bandwidth = a.positive("dob");
  t.mpc.pole = a.positive("pole");
  const long terms = a.integer("terms");
  if (terms < 1 || terms > kMaxLaguerreTerms) {
    a.fail("terms", "must be in [1, " + std::to_string(kMaxLaguerreTerms) + "], got " +
                        std::to_string(terms));
  }
  t.mpc.terms = static_cast<int>(terms);
  t.mpc.horizon_s = a.positive("horizon");
  t.mpc.alpha = a.positive("alpha");  // α > 0: the design model A - αI must be Hurwitz
  t.mpc.beta = a.non_negative("beta");
  return t;
}

EstimatorSettings parse_estimator(const util::ConfigNode& e) {
  EstimatorSettings s;
  const std::string type = e.text("type");
  if (type == "lpf") {
    e.only_keys({"type", "velocity_cutoff", "measurement_bias"});
    s.kind = estimation::EstimatorKind::kLpf;
    s.lpf_cutoff = positive_vec8(e, "velocity_cutoff", false);
  } else if (type == "kf") {
    e.only_keys(
        {"type", "accel_noise", "disturbance_noise", "measurement_std", "measurement_bias"});
    s.kind = estimation::EstimatorKind::kKf;
    s.kf_accel_noise = positive_vec8(e, "accel_noise", true);
    s.kf_disturbance_noise = positive_vec8(e, "disturbance_noise", false);
    s.kf_measurement_std = positive_vec8(e, "measurement_std", false);
  } else {
    e.fail("type", "expected lpf or kf, got '" + type + "'");
  }
  s.measurement_bias = vec8(e, "measurement_bias");
  return s;
}

ConstraintSettings parse_constraints(const util::ConfigNode& c) {
  c.only_keys({"enabled", "u_min", "u_max", "instants", "rotor_share", "tilt_limit", "max_sweeps",
               "tolerance"});
  ConstraintSettings s;
  s.enabled = c.boolean("enabled");
  s.u_min = vec6(c, "u_min");
  s.u_max = vec6(c, "u_max");
  for (int i = 0; i < 6; ++i) {
    if (!(s.u_min(i) < s.u_max(i))) {
      c.fail("u_max", "element " + std::to_string(i) + " must exceed u_min");
    }
  }
  const std::vector<double> inst = c.numbers("instants");
  if (inst.empty() || inst.size() > static_cast<std::size_t>(kMaxConstraintInstants)) {
    c.fail("instants", "expected 1 to " + std::to_string(kMaxConstraintInstants) + " instants");
  }
  if (inst[0] != 0.0) c.fail("instants", "the first instant must be 0");
  for (std::size_t i = 1; i < inst.size(); ++i) {
    if (!(inst[i] > inst[i - 1])) c.fail("instants", "must be strictly increasing");
  }
  s.instant_count = static_cast<int>(inst.size());
  for (std::size_t i = 0; i < inst.size(); ++i) s.instants_s[i] = inst[i];
  const std::array<double, 4> share = c.fixed_numbers<4>("rotor_share");
  for (double v : share) {
    if (!(v > 0.0) || v > 1.0) c.fail("rotor_share", "each share must be in (0, 1]");
  }
  s.rotor_share = share;
  s.tilt_limit_rad = c.number_in("tilt_limit", 0.0, 1.2);
  const long sweeps = c.integer("max_sweeps");
  if (sweeps < 1 || sweeps > 10000) c.fail("max_sweeps", "must be in [1, 10000]");
  s.max_sweeps = static_cast<int>(sweeps);
  s.tolerance = c.positive("tolerance");
  return s;
}

ActuatorModelSettings parse_actuator_model(const util::ConfigNode& a) {
  a.only_keys({"rotor_lag_ms", "servo_lag_ms", "attitude_lag_ms", "loop_delay_periods"});
  ActuatorModelSettings s;
  s.rotor_lag_s = a.number_in("rotor_lag_ms", 0.0, 1000.0) * 1e-3;
  s.servo_lag_s = a.number_in("servo_lag_ms", 0.0, 1000.0) * 1e-3;
  s.attitude_lag_s = a.number_in("attitude_lag_ms", 0.0, 1000.0) * 1e-3;
  const long n = a.integer("loop_delay_periods");
  if (n < 0 || n > kMaxLoopDelayPeriods) {
    a.fail("loop_delay_periods", "must be in [0, " + std::to_string(kMaxLoopDelayPeriods) + "]");
  }
  s.loop_delay_periods = static_cast<int>(n);
  return s;
}

DegradationSettings parse_degradation(const util::ConfigNode& d) {
  d.only_keys({"give_up_heading", "engage_after_s", "heading_return_s"});
  DegradationSettings s;
  s.give_up_heading = d.boolean("give_up_heading");
  s.engage_after_s = d.number_in("engage_after_s", 0.0, 10.0);
  s.heading_return_s = d.number_in("heading_return_s", 1e-3, 100.0);
  return s;
}

ControllerProfile parse_profile(const util::ConfigNode& root, const std::string& name) {
  root.only_keys({"profiles"});
  const util::ConfigNode profiles = root.child("profiles");
  if (!profiles.has(name)) {
    std::string known;
    for (const std::string& k : profiles.keys()) known += (known.empty() ? "" : ", ") + k;
    profiles.fail(name, "no such profile (known: " + known + ")");
  }
  const util::ConfigNode p = profiles.child(name);
  p.only_keys({"description", "period", "estimator", "feedforward", "attitude_reference", "axes",
               "constraints", "actuator_model", "degradation"});
  ControllerProfile out;
  out.name = name;
  out.source = root.file();
  out.description = p.text("description");
  out.period_s = p.number_in("period", 1e-5, 0.1);
  out.estimator = parse_estimator(p.child("estimator"));
  out.feedforward = p.boolean("feedforward");
  const std::string att = p.text("attitude_reference");
  if (att == "small_angle") {
    out.attitude_reference = AttitudeReferenceMode::kSmallAngle;
  } else if (att == "exact") {
    out.attitude_reference = AttitudeReferenceMode::kExact;
  } else {
    p.fail("attitude_reference", "expected small_angle or exact, got '" + att + "'");
  }
  const util::ConfigNode axes = p.child("axes");
  axes.only_keys(std::vector<std::string>(kAxisNames, kAxisNames + kAxisCount));
  for (int i = 0; i < kAxisCount; ++i) {
    out.axes[static_cast<std::size_t>(i)] = parse_axis(axes.child(kAxisNames[i]));
  }
  out.constraints = parse_constraints(p.child("constraints"));
  if (p.has("actuator_model")) out.actuator_model = parse_actuator_model(p.child("actuator_model"));
  if (p.has("degradation")) out.degradation = parse_degradation(p.child("degradation"));
  // The KF design and the DOb discretisation need the period; check the sampled Laguerre
  // prediction instants fit in the horizon.
  for (int i = 0; i < kAxisCount; ++i) {
    const double tp = out.axes[static_cast<std::size_t>(i)].mpc.horizon_s;
    const double last =
        out.constraints.instants_s[static_cast<std::size_t>(out.constraints.instant_count - 1)];
    if (last > tp) {
      p.child("constraints")
          .fail("instants", std::string("beyond the horizon of axis ") + kAxisNames[i]);
    }
  }
  return out;
}

}  // namespace

double ActuatorModelSettings::axis_lag_s(int q_index) const {
  switch (q_index) {
    case model::kZ:
    case model::kPsi:
    case model::kTheta:
    case model::kPhi:
      return rotor_lag_s;
    case model::kTheta1:
    case model::kTheta2:
      return servo_lag_s;
    default:
      return attitude_lag_s;
  }
}

const char* axis_name(int q_index) {
  if (q_index < 0 || q_index >= kAxisCount) return "?";
  return kAxisNames[q_index];
}

ControllerProfile load_controller_profile(const std::string& yaml_path, const std::string& name) {
  return parse_profile(util::ConfigNode::load_file(yaml_path), name);
}

ControllerProfile parse_controller_profile(const std::string& yaml_text, const std::string& origin,
                                           const std::string& name) {
  return parse_profile(util::ConfigNode::load_string(yaml_text, origin), name);
}

std::vector<std::string> list_controller_profiles(const std::string& yaml_path) {
  const util::ConfigNode root = util::ConfigNode::load_file(yaml_path);
  return root.child("profiles").keys();
}

std::string default_controller_file(const std::string& executable_path) {
  return util::shipped_file(executable_path, "deploy/config/controller.yaml");
}

}  // namespace amsys::control
