#include "amsys/model/params.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

namespace amsys::model {
namespace {

using util::ConfigNode;

[[noreturn]] void refuse(const VehicleParams& p, const std::string& key, const std::string& why) {
  throw ConfigError((p.source.empty() ? std::string("vehicle parameters") : p.source) + ": key '" +
                    key + "': " + why);
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void require_positive(const VehicleParams& p, const std::string& key, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) refuse(p, key, "must be positive, got " + num(v));
}

void require_non_negative(const VehicleParams& p, const std::string& key, double v) {
  if (!std::isfinite(v) || v < 0.0) refuse(p, key, "must not be negative, got " + num(v));
}

void require_finite(const VehicleParams& p, const std::string& key, double v) {
  if (!std::isfinite(v)) refuse(p, key, "must be a finite number, got " + num(v));
}

// A rigid body's inertia about its CoM must be symmetric positive definite and its principal
// moments must satisfy the triangle inequality (otherwise no mass distribution has it).
void require_inertia(const VehicleParams& p, const std::string& key, const Mat3& inertia) {
  if (!inertia.allFinite()) refuse(p, key, "must be finite");
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * inertia.norm()) {
    refuse(p, key, "must be symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(inertia);
  const Vec3 e = eig.eigenvalues();
  if (!(e.minCoeff() > 0.0)) {
    refuse(p, key, "must be positive definite (smallest eigenvalue " + num(e.minCoeff()) + ")");
  }
  if (e[0] + e[1] < e[2] * (1.0 - 1e-9)) {
    refuse(p, key,
           "principal moments violate the triangle inequality (" + num(e[0]) + " + " + num(e[1]) +
               " < " + num(e[2]) + ")");
  }
}

Mat3 diagonal_inertia(double ixx, double iyy, double izz) {
  Mat3 m = Mat3::Zero();
  m.diagonal() << ixx, iyy, izz;
  return m;
}

// `key` holds either one number (used for all N) or a list of N numbers.
template <std::size_t N>
std::array<double, N> one_or_many(const ConfigNode& node, const std::string& key) {
  if (node.has(key) && node.raw()[key].IsSequence()) return node.fixed_numbers<N>(key);
  std::array<double, N> out{};
  out.fill(node.number(key));
  return out;
}

Mat3 read_inertia(const ConfigNode& node) {
  const auto diag = node.fixed_numbers<3>("inertia");
  Mat3 m = diagonal_inertia(diag[0], diag[1], diag[2]);
  if (node.has("inertia_products")) {
    const auto prod = node.fixed_numbers<3>("inertia_products");  // Ixy, Ixz, Iyz
    m(0, 1) = m(1, 0) = prod[0];
    m(0, 2) = m(2, 0) = prod[1];
    m(1, 2) = m(2, 1) = prod[2];
  }
  return m;
}

VehicleParams from_config(const ConfigNode& root) {
  root.only_keys({"gravity", "body", "rotors", "servos", "arm", "payload", "sensors"});
  VehicleParams p;
  p.source = root.file();
  p.g = root.number("gravity");

  const ConfigNode body = root.child("body");
  body.only_keys({"mass", "inertia", "inertia_products"});
  p.body_mass = body.number("mass");
  p.body_inertia = read_inertia(body);

  const ConfigNode rotors = root.child("rotors");
  rotors.only_keys(
      {"arm_length", "thrust_coefficient", "drag_coefficient", "thrust_min", "thrust_max"});
  p.d = rotors.number("arm_length");
  p.kf = one_or_many<4>(rotors, "thrust_coefficient");
  p.km = one_or_many<4>(rotors, "drag_coefficient");
  const double thrust_min = rotors.number("thrust_min");
  const double thrust_max = rotors.number("thrust_max");

  const ConfigNode servos = root.child("servos");
  servos.only_keys({"torque_constant", "torque_max"});
  p.ktau = one_or_many<2>(servos, "torque_constant");
  const auto torque_max = servos.fixed_numbers<2>("torque_max");

  for (int j = 0; j < 4; ++j) {
    p.u_min[j] = thrust_min;
    p.u_max[j] = thrust_max;
  }
  for (int j = 0; j < 2; ++j) {
    p.u_min[4 + j] = -torque_max[static_cast<std::size_t>(j)];
    p.u_max[4 + j] = torque_max[static_cast<std::size_t>(j)];
  }

  const ConfigNode arm = root.child("arm");
  arm.only_keys({"base_offset", "base_rotation", "dh", "link1", "link2"});
  p.d0 = arm.number("base_offset");
  const auto r0 = arm.fixed_numbers<9>("base_rotation");
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.base_rotation(i, j) = r0[static_cast<std::size_t>(3 * i + j)];
  }
  if (!arm.has("dh")) arm.fail("dh", "missing");
  const ConfigNode dh(arm.raw()["dh"], arm.file(), arm.key_path("dh"));
  const std::vector<ConfigNode> rows = dh.items();
  if (rows.size() != 2)
    dh.fail("", "expected 2 rows (two revolute joints), got " + std::to_string(rows.size()));
  for (std::size_t i = 0; i < 2; ++i) {
    rows[i].only_keys({"theta_offset", "d", "a", "alpha"});
    p.dh[i].theta_offset = rows[i].number("theta_offset");
    p.dh[i].d = rows[i].number("d");
    p.dh[i].a = rows[i].number("a");
    p.dh[i].alpha = rows[i].number("alpha");
  }
  const ConfigNode link1 = arm.child("link1");
  link1.only_keys({"mass", "com", "inertia", "inertia_products"});
  p.link1_mass = link1.number("mass");
  p.lc1 = link1.number("com");
  p.link1_inertia = read_inertia(link1);
  const ConfigNode link2 = arm.child("link2");
  link2.only_keys({"mass", "com", "inertia", "inertia_products"});
  p.link2_mass = link2.number("mass");
  p.lc2 = link2.number("com");
  p.link2_inertia = read_inertia(link2);

  const ConfigNode payload = root.child("payload");
  payload.only_keys({"mass"});
  p.payload_mass = payload.number("mass");

  const ConfigNode sensors = root.child("sensors");
  sensors.only_keys({"noise_mean", "noise_std"});
  const auto mean = one_or_many<8>(sensors, "noise_mean");
  const auto std_dev = one_or_many<8>(sensors, "noise_std");
  for (int i = 0; i < 8; ++i) {
    p.noise_mean[i] = mean[static_cast<std::size_t>(i)];
    p.noise_std[i] = std_dev[static_cast<std::size_t>(i)];
  }

  finalize_vehicle_params(p);
  return p;
}

}  // namespace

void finalize_vehicle_params(VehicleParams& p) {
  require_non_negative(p, "gravity", p.g);
  require_positive(p, "body.mass", p.body_mass);
  require_inertia(p, "body.inertia", p.body_inertia);
  require_positive(p, "rotors.arm_length", p.d);
  for (std::size_t j = 0; j < 4; ++j) {
    require_positive(p, "rotors.thrust_coefficient", p.kf[j]);
    require_positive(p, "rotors.drag_coefficient", p.km[j]);
    p.gamma[j] = p.km[j] / p.kf[j];
  }
  for (int j = 0; j < 4; ++j) {
    require_non_negative(p, "rotors.thrust_min", p.u_min[j]);
    require_positive(p, "rotors.thrust_max", p.u_max[j]);
    if (!(p.u_max[j] > p.u_min[j])) refuse(p, "rotors.thrust_max", "must exceed thrust_min");
    p.rotor_speed_max[static_cast<std::size_t>(j)] =
        std::sqrt(p.u_max[j] / p.kf[static_cast<std::size_t>(j)]);
  }
  for (std::size_t j = 0; j < 2; ++j) require_positive(p, "servos.torque_constant", p.ktau[j]);
  for (int j = 4; j < 6; ++j) {
    require_positive(p, "servos.torque_max", p.u_max[j]);
    if (p.u_min[j] != -p.u_max[j]) refuse(p, "servos.torque_max", "limits must be symmetric");
  }
  require_finite(p, "arm.base_offset", p.d0);
  const Mat3& r0 = p.base_rotation;
  if (!r0.allFinite() || (r0 * r0.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      std::abs(r0.determinant() - 1.0) > 1e-9) {
    refuse(p, "arm.base_rotation", "must be a rotation matrix (orthonormal, determinant +1)");
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string row = "arm.dh[" + std::to_string(i) + "]";
    require_finite(p, row + ".theta_offset", p.dh[i].theta_offset);
    require_finite(p, row + ".d", p.dh[i].d);
    require_positive(p, row + ".a", p.dh[i].a);
    require_finite(p, row + ".alpha", p.dh[i].alpha);
  }
  p.L1 = p.dh[0].a;
  p.L2 = p.dh[1].a;
  require_positive(p, "arm.link1.mass", p.link1_mass);
  require_non_negative(p, "arm.link1.com", p.lc1);
  require_inertia(p, "arm.link1.inertia", p.link1_inertia);
  require_positive(p, "arm.link2.mass", p.link2_mass);
  require_non_negative(p, "arm.link2.com", p.lc2);
  require_inertia(p, "arm.link2.inertia", p.link2_inertia);
  require_non_negative(p, "payload.mass", p.payload_mass);
  for (int i = 0; i < 8; ++i) {
    require_finite(p, "sensors.noise_mean", p.noise_mean[i]);
    require_non_negative(p, "sensors.noise_std", p.noise_std[i]);
  }
}

const VehicleParams& default_vehicle_params() {
  static const VehicleParams params = [] {
    VehicleParams p;
    p.source = "built-in";
    p.g = 9.81;
    p.body_mass = 1.055;
    p.body_inertia = diagonal_inertia(0.0105, 0.0105, 0.020);
    p.d = 0.21;
    p.kf.fill(9.9865e-6);
    p.km.fill(1.598e-7);
    p.ktau = {1.0, 1.0};
    p.d0 = 0.06;
    p.base_rotation << 0, 0, 1, 0, 1, 0, -1, 0, 0;
    p.dh[0] = DhRow{0.0, 0.0, 0.07, -std::numbers::pi / 2.0};
    p.dh[1] = DhRow{0.0, 0.0, 0.15, 0.0};
    p.link1_mass = 0.060;
    p.lc1 = 0.05;
    p.link1_inertia = diagonal_inertia(1.5e-5, 4.0e-5, 4.0e-5);
    p.link2_mass = 0.085;
    p.lc2 = 0.10;
    p.link2_inertia = diagonal_inertia(1.5e-5, 1.6e-4, 1.6e-4);
    p.u_min << 0, 0, 0, 0, -0.7, -0.4;
    p.u_max << 8, 8, 8, 8, 0.7, 0.4;
    p.payload_mass = 0.150;
    p.noise_mean.setConstant(1e-3);
    p.noise_std.setConstant(5e-3);
    finalize_vehicle_params(p);
    return p;
  }();
  return params;
}

VehicleParams load_vehicle_params(const std::string& yaml_path) {
  return from_config(ConfigNode::load_file(yaml_path));
}

VehicleParams parse_vehicle_params(const std::string& yaml_text, const std::string& origin) {
  return from_config(ConfigNode::load_string(yaml_text, origin));
}

double total_mass(const VehicleParams& p, bool payload) {
  return p.body_mass + p.link1_mass + p.link2_mass + (payload ? p.payload_mass : 0.0);
}

std::string default_vehicle_file(const std::string& executable_path) {
  return util::shipped_file(executable_path, "deploy/config/vehicle.yaml");
}

}  // namespace amsys::model
