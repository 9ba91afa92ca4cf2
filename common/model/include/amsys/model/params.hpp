#pragma once

#include <array>
#include <string>

#include "amsys/model/types.hpp"

namespace amsys::model {

// One row of the standard Denavit-Hartenberg table: A_i = Rz(theta_i + theta_offset) Tz(d) Tx(a)
// Rx(alpha).
struct DhRow {
  double theta_offset = 0.0;  // rad, added to the joint variable
  double d = 0.0;             // m
  double a = 0.0;             // m, link length
  double alpha = 0.0;         // rad, link twist
};

// Physical parameters of the quadrotor + 2-link arm (docs/model.md §2 by default).
// Built once by load_vehicle_params() or default_vehicle_params() and then only read: every
// algorithm takes it as `const VehicleParams&`. Validated on construction
// (validate_vehicle_params).
struct VehicleParams {
  double g = 9.81;  // m/s^2, gravity acts along -z of the world frame

  // Body 0: quadrotor + fixed arm base; CoM at the origin of the body frame.
  double body_mass = 0.0;            // m_0, kg
  Mat3 body_inertia = Mat3::Zero();  // I_0 about the CoM, body axes, kg m^2

  // Rotors (paper eqs. 1-2 and 6): rotor 1 at (+d, 0), 2 at (0, -d), 3 at (-d, 0), 4 at (0, +d).
  double d = 0.0;                           // rotor arm length, m
  std::array<double, 4> kf{};               // thrust coefficient Kf_j, N s^2/rad^2
  std::array<double, 4> km{};               // drag coefficient Km_j, N m s^2/rad^2
  std::array<double, 4> gamma{};            // gamma_j = Km_j / Kf_j, m (derived)
  std::array<double, 4> rotor_speed_max{};  // sqrt(u_max_j / Kf_j), rad/s (derived)

  // Servos: tau_joint = Ktau * u.
  std::array<double, 2> ktau{};

  // Arm: base frame Sigma_0 at p^b_0 = (0, 0, -d0) with rotation R^b_0, then the DH table.
  double d0 = 0.0;                        // m
  Mat3 base_rotation = Mat3::Identity();  // R^b_0
  std::array<DhRow, 2> dh{};
  double L1 = 0.0;  // = dh[0].a, m
  double L2 = 0.0;  // = dh[1].a, m (joint-2 axis to end-effector point)

  // Links: CoM on the link's x axis at lc_i from joint i (docs/model.md §3.2), inertia about the
  // CoM in the DH frame i axes.
  double link1_mass = 0.0;
  double lc1 = 0.0;
  Mat3 link1_inertia = Mat3::Zero();
  double link2_mass = 0.0;
  double lc2 = 0.0;
  Mat3 link2_inertia = Mat3::Zero();

  // Physical actuator limits the plant clips to: rotors [0, 8] N, servos +-0.7 / +-0.4 N m.
  Vec6 u_min = Vec6::Zero();
  Vec6 u_max = Vec6::Zero();

  // Payload: point mass at the end-effector point while grasped.
  double payload_mass = 0.0;  // kg

  // Measurement noise added to each component of q (m or rad).
  Vec8 noise_mean = Vec8::Zero();
  Vec8 noise_std = Vec8::Zero();

  std::string source;  // file the values came from, or "built-in"
};

// The proposed set of docs/model.md §2, without reading a file (same values as
// deploy/config/vehicle.yaml).
const VehicleParams& default_vehicle_params();

// Loads and validates a vehicle file. Throws amsys::ConfigError naming the file and the key
// ("vehicle.yaml: key 'body.mass': must be positive, got -1.000000").
VehicleParams load_vehicle_params(const std::string& yaml_path);
// Same from YAML text; `origin` names it in errors.
VehicleParams parse_vehicle_params(const std::string& yaml_text, const std::string& origin);

// Recomputes the derived fields (gamma, rotor_speed_max, L1, L2) and checks every value; throws
// amsys::ConfigError naming the field (for parameter sets changed in code, e.g. g = 0 in a test).
void finalize_vehicle_params(VehicleParams& params);

// m_0 + m_1 + m_2 (+ payload).
double total_mass(const VehicleParams& params, bool payload);

// The default vehicle file: the shipped deploy/config/vehicle.yaml (util::shipped_file).
std::string default_vehicle_file(const std::string& executable_path);

}  // namespace amsys::model
