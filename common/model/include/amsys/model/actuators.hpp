#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

namespace amsys::model {

// The six actuators in the order of u = [F1, F2, F3, F4, tau_m1, tau_m2].
enum class Actuator : int { rotor1 = 0, rotor2, rotor3, rotor4, joint1, joint2 };
inline constexpr int kActuatorCount = 6;

inline constexpr int index_of(Actuator a) {
  return static_cast<int>(a);
}
inline constexpr bool is_rotor(Actuator a) {
  return index_of(a) < 4;
}
// "rotor1" .. "rotor4", "joint1", "joint2".
std::string_view actuator_name(Actuator a);
std::optional<Actuator> parse_actuator(std::string_view name);

// How the real actuators differ from the nominal model (1 = nominal). The controller's model
// always uses the defaults; only the plant applies other values (docs/model.md §7.3, §10).
struct ActuatorGains {
  std::array<double, 4> thrust_efficiency{1, 1, 1, 1};  // lambda_j: F_applied = lambda_j F_cmd
  std::array<double, 4> drag_ratio_gain{1, 1, 1, 1};    // gamma_j,applied = gain_j gamma_j
  std::array<double, 2> torque_efficiency{1, 1};        // Ktau_j,applied = eff_j Ktau_j

  bool nominal() const;
  bool operator==(const ActuatorGains&) const = default;
};

// Rotor j: thrust F = Kf Omega^2 (eq. 1) and drag moment M = Km Omega^2 (eq. 2).
inline double rotor_thrust(double kf, double omega) {
  return kf * omega * omega;
}
inline double rotor_drag_moment(double km, double omega) {
  return km * omega * omega;
}
double rotor_speed_for_thrust(double kf, double thrust);  // Omega >= 0; 0 for thrust <= 0
// Rotor speeds (rad/s) that produce the thrusts u[0..3] with the nominal Kf.
std::array<double, 4> rotor_speeds(const VehicleParams& params, const Vec6& u);

// Clips u to the physical limits [u_min, u_max] of the vehicle; adds one to clip_counts[j] for
// each component that had to be clipped (pass nullptr to skip counting).
Vec6 clip_to_limits(const VehicleParams& params, const Vec6& u,
                    std::array<std::uint64_t, 6>* clip_counts = nullptr);

// What the actuators really deliver for u: [lambda_j F_j, eff_j tau_mj]. (A drag-ratio change
// shows only in the yaw moment, see body_moment.)
Vec6 effective_inputs(const Vec6& u, const ActuatorGains& gains);

// Total rotor force and moment on the body, in body axes, for inputs u (rows 3-6 of N, eq. 6):
// force (0, 0, sum F), moment (m_x, m_y, m_z) = (N row phi, N row theta, N row psi) u.
Vec3 body_force(const VehicleParams& params, const Vec6& u, const ActuatorGains& gains = {});
Vec3 body_moment(const VehicleParams& params, const Vec6& u, const ActuatorGains& gains = {});

// Position of rotor j (0..3) in the body frame (in the plane of the CoM).
Vec3 rotor_position(const VehicleParams& params, int j);
// Sign of rotor j's reaction (yaw) moment, +1 for rotors 1 and 3, -1 for 2 and 4 (eq. 6).
inline double rotor_yaw_sign(int j) {
  return (j % 2 == 0) ? 1.0 : -1.0;
}

}  // namespace amsys::model
