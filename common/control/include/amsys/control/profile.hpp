#pragma once

#include <array>
#include <string>
#include <vector>

#include "amsys/control/laguerre_mpc.hpp"
#include "amsys/estimation/estimator.hpp"
#include "amsys/model/types.hpp"

// Controller profiles: every tuning value of the DOb + Laguerre MPC controller, loaded from
// deploy/config/controller.yaml (profiles `paper`, `paper-stable`, `tuned`, `robust`).
namespace amsys::control {

inline constexpr const char* kDefaultProfile = "tuned";
inline constexpr int kAxisCount = 8;  // q order: x y z psi theta phi theta1 theta2
inline constexpr int kMaxConstraintInstants = 8;

// "x", "y", "z", "psi", "theta", "phi", "theta1", "theta2".
const char* axis_name(int q_index);

enum class AttitudeReferenceMode { kSmallAngle, kExact };

// One axis: DOb nominal inertia Mn_i and bandwidth g_i (Table 1 Mn, P) and its MPC design.
struct AxisTuning {
  double nominal_inertia = 1.0;  // Mn_i (kg or kg m^2)
  double dob_bandwidth = 1.0;    // g_i, rad/s
  LaguerreParams mpc;
};

// Estimator settings of a profile; the Kalman filter's inertias come from the vehicle
// (nominal rigid-body diag M(q0)), not from the profile.
struct EstimatorSettings {
  estimation::EstimatorKind kind = estimation::EstimatorKind::kLpf;
  model::Vec8 measurement_bias = model::Vec8::Zero();
  model::Vec8 lpf_cutoff = model::Vec8::Constant(100.0);
  model::Vec8 kf_accel_noise = model::Vec8::Zero();
  model::Vec8 kf_disturbance_noise = model::Vec8::Ones();
  model::Vec8 kf_measurement_std = model::Vec8::Constant(5e-3);
};

// How the actuator limits enter the MPC (docs/control.md §2.4).
struct ConstraintSettings {
  bool enabled = true;
  model::Vec6 u_min = model::Vec6::Zero();  // Table 1 (controller limits, also the last guard)
  model::Vec6 u_max = model::Vec6::Zero();
  // Prediction instants τ_j (s) at which the bounds are imposed; the first is 0.
  std::array<double, kMaxConstraintInstants> instants_s{};
  int instant_count = 1;
  // Share of each rotor's thrust margin that the z, psi, theta, phi axes may use per step.
  std::array<double, 4> rotor_share{0.25, 0.25, 0.25, 0.25};
  double tilt_limit_rad = 0.0;  // |f_x|, |f_y| <= tan(tilt) f_z on the x/y axes; 0 = none
  int max_sweeps = 80;          // Hildreth
  double tolerance = 1e-10;     // Hildreth ‖Δλ‖²
};

// What the controller is told of its actuators and loop (docs/control.md §10): one nominal
// first-order time constant for the rotors' thrust and one for the servos (the plant of
// docs/model.md §16.1 may have other ones, and spin-up and braking apart), and the known loop
// delay (sensor + command) in periods. Absent from a profile: all zero, and the controller is
// the one of §1 exactly.
inline constexpr int kMaxLoopDelayPeriods = 32;
struct ActuatorModelSettings {
  double rotor_lag_s = 0.0;
  double servo_lag_s = 0.0;
  // x, y act through the attitude loop: its response, taken as a first-order lag, in their
  // design model (0: the model of eq. 14).
  double attitude_lag_s = 0.0;
  int loop_delay_periods = 0;
  bool any() const {
    return rotor_lag_s > 0.0 || servo_lag_s > 0.0 || attitude_lag_s > 0.0 || loop_delay_periods > 0;
  }
  // The time constant of an axis's actuator: the rotors' on z, ψ, θ, φ, the servos' on θ1, θ2,
  // the attitude loop's on x, y.
  double axis_lag_s(int q_index) const;
};

// Past the feasibility boundary (docs/control.md §9.5): when the rotor forces the allocation is
// asked for have left the controller's rotor limits for engage_after_s in a row (saturation that
// lasts, not one step of a transient), the yaw torque gives way first (the one nearest to the
// request that keeps the rotors within their limits) so that thrust and the roll/pitch torques,
// hence position and the end-effector, keep the rotors; the heading authority climbs back at
// 1 / heading_return_s once the rotors have room again. Absent from a profile: off, and the
// allocation is eq. (17) exactly.
struct DegradationSettings {
  bool give_up_heading = false;
  double engage_after_s = 0.03;   // s of rotor saturation in a row before heading gives way
  double heading_return_s = 1.0;  // s from no heading authority to full
};

struct ControllerProfile {
  std::string name;
  std::string description;
  std::string source;      // file it came from
  double period_s = 1e-3;  // control period Ts
  std::array<AxisTuning, kAxisCount> axes{};
  EstimatorSettings estimator;
  bool feedforward = false;  // x_s = [q̈_r; q̇_r; q_r] (docs/control.md §2.3) instead of [0; 0; q_r]
  AttitudeReferenceMode attitude_reference = AttitudeReferenceMode::kSmallAngle;
  ConstraintSettings constraints;
  ActuatorModelSettings actuator_model;  // optional key `actuator_model`
  DegradationSettings degradation;       // optional key `degradation`
};

// Loads profile `name` from a controller file. Throws amsys::ConfigError naming file and key:
// "controller.yaml: key 'profiles.tuned.axes.x.beta': missing".
ControllerProfile load_controller_profile(const std::string& yaml_path, const std::string& name);
ControllerProfile parse_controller_profile(const std::string& yaml_text, const std::string& origin,
                                           const std::string& name);
std::vector<std::string> list_controller_profiles(const std::string& yaml_path);

// The default controller profiles file: the shipped deploy/config/controller.yaml
// (util::shipped_file).
std::string default_controller_file(const std::string& executable_path);

}  // namespace amsys::control
