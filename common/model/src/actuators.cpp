#include "amsys/model/actuators.hpp"

#include <algorithm>
#include <cmath>

namespace amsys::model {
namespace {
constexpr std::array<std::string_view, kActuatorCount> kNames = {"rotor1", "rotor2", "rotor3",
                                                                 "rotor4", "joint1", "joint2"};
}

std::string_view actuator_name(Actuator a) {
  return kNames[static_cast<std::size_t>(index_of(a))];
}

std::optional<Actuator> parse_actuator(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (kNames[i] == name) return static_cast<Actuator>(i);
  }
  return std::nullopt;
}

bool ActuatorGains::nominal() const {
  return *this == ActuatorGains{};
}

double rotor_speed_for_thrust(double kf, double thrust) {
  return thrust > 0.0 ? std::sqrt(thrust / kf) : 0.0;
}

std::array<double, 4> rotor_speeds(const VehicleParams& p, const Vec6& u) {
  std::array<double, 4> w{};
  for (std::size_t j = 0; j < 4; ++j)
    w[j] = rotor_speed_for_thrust(p.kf[j], u[static_cast<int>(j)]);
  return w;
}

Vec6 clip_to_limits(const VehicleParams& p, const Vec6& u, std::array<std::uint64_t, 6>* counts) {
  Vec6 out;
  for (int j = 0; j < 6; ++j) {
    out[j] = std::clamp(u[j], p.u_min[j], p.u_max[j]);
    if (counts != nullptr && out[j] != u[j]) ++(*counts)[static_cast<std::size_t>(j)];
  }
  return out;
}

Vec6 effective_inputs(const Vec6& u, const ActuatorGains& gains) {
  Vec6 out;
  for (int j = 0; j < 4; ++j) out[j] = gains.thrust_efficiency[static_cast<std::size_t>(j)] * u[j];
  for (int j = 0; j < 2; ++j) {
    out[4 + j] = gains.torque_efficiency[static_cast<std::size_t>(j)] * u[4 + j];
  }
  return out;
}

Vec3 rotor_position(const VehicleParams& p, int j) {
  // eq. (6): rotor 1 at +x_b, 2 at -y_b, 3 at -x_b, 4 at +y_b.
  switch (j) {
    case 0:
      return Vec3(p.d, 0, 0);
    case 1:
      return Vec3(0, -p.d, 0);
    case 2:
      return Vec3(-p.d, 0, 0);
    default:
      return Vec3(0, p.d, 0);
  }
}

Vec3 body_force(const VehicleParams&, const Vec6& u, const ActuatorGains& gains) {
  double sum = 0.0;
  for (int j = 0; j < 4; ++j) sum += gains.thrust_efficiency[static_cast<std::size_t>(j)] * u[j];
  return Vec3(0, 0, sum);
}

Vec3 body_moment(const VehicleParams& p, const Vec6& u, const ActuatorGains& gains) {
  Vec3 m = Vec3::Zero();
  for (int j = 0; j < 4; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    const double f = gains.thrust_efficiency[js] * u[j];
    const Vec3 r = rotor_position(p, j);
    m += r.cross(Vec3(0, 0, f));
    m.z() += rotor_yaw_sign(j) * p.gamma[js] * gains.drag_ratio_gain[js] * f;
  }
  return m;
}

}  // namespace amsys::model
