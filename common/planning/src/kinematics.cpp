#include "amsys/planning/kinematics.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace amsys::planning {

Mat3 rot_z(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 r;
  r << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return r;
}

Mat3 rotation_zyx(double yaw, double pitch, double roll) {
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cr = std::cos(roll), sr = std::sin(roll);
  Mat3 ry, rx;
  ry << cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp;
  rx << 1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr;
  return rot_z(yaw) * ry * rx;
}

Mat3 rotation_from_quaternion(double w, double x, double y, double z) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(std::abs(n - 1.0) <= 1e-6)) {
    throw std::invalid_argument("quaternion norm is " + std::to_string(n) + ", expected 1");
  }
  return Eigen::Quaterniond(w / n, x / n, y / n, z / n).toRotationMatrix();
}

double rotation_angle_between(const Mat3& ra, const Mat3& rb) {
  const Mat3 d = ra.transpose() * rb;
  // Robust for small and large angles: atan2(|axis part|, trace part).
  const Vec3 v(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
  return std::atan2(0.5 * v.norm(), 0.5 * (d.trace() - 1.0));
}

Vec3 arm_position_in_body(const ArmGeometry& arm, double theta1, double theta2) {
  const double c1 = std::cos(theta1), s1 = std::sin(theta1);
  const double c2 = std::cos(theta2), s2 = std::sin(theta2);
  const double reach = arm.link1_m + arm.link2_m * c2;
  return Vec3(-arm.link2_m * s2, s1 * reach, -arm.base_offset_m - c1 * reach);
}

Mat3 arm_rotation_in_body(double theta1, double theta2) {
  const double c1 = std::cos(theta1), s1 = std::sin(theta1);
  const double c2 = std::cos(theta2), s2 = std::sin(theta2);
  Mat3 r;
  r << -s2, -c2, 0.0, s1 * c2, -s1 * s2, c1, -c1 * c2, c1 * s2, s1;
  return r;
}

EndEffectorPose hover_end_effector_pose(const ArmGeometry& arm, const Vec6& zeta) {
  const Mat3 rb = rot_z(zeta[kYaw]);
  EndEffectorPose pose;
  pose.position = zeta.head<3>() + rb * arm_position_in_body(arm, zeta[kJoint1], zeta[kJoint2]);
  pose.rotation = rb * arm_rotation_in_body(zeta[kJoint1], zeta[kJoint2]);
  return pose;
}

std::optional<Vec6> inverse_kinematics(const ArmGeometry& arm, const EndEffectorPose& pose,
                                       double yaw_hint, double singular_margin) {
  const Mat3& r = pose.rotation;
  if (!r.allFinite() || !pose.position.allFinite()) return std::nullopt;
  // The third row of R_e = Rz(ψ) R^b_e(θ1, θ2) does not depend on ψ: it gives both joints.
  const double c1 = std::hypot(r(2, 0), r(2, 1));
  if (!(c1 > singular_margin)) return std::nullopt;
  const double theta1 = std::atan2(r(2, 2), c1);
  const double theta2 = std::atan2(r(2, 1), -r(2, 0));
  const Mat3 mz = r * arm_rotation_in_body(theta1, theta2).transpose();
  double yaw = std::atan2(mz(1, 0), mz(0, 0));
  constexpr double two_pi = 2.0 * std::numbers::pi;
  yaw += two_pi * std::round((yaw_hint - yaw) / two_pi);
  Vec6 zeta;
  zeta.head<3>() = pose.position - rot_z(yaw) * arm_position_in_body(arm, theta1, theta2);
  zeta[kYaw] = yaw;
  zeta[kJoint1] = theta1;
  zeta[kJoint2] = theta2;
  // Verify by the forward kinematics: catches rotations that are not rotations.
  const EndEffectorPose check = hover_end_effector_pose(arm, zeta);
  if ((check.position - pose.position).norm() > 1e-9 || (check.rotation - r).norm() > 1e-9) {
    return std::nullopt;
  }
  return zeta;
}

}  // namespace amsys::planning
