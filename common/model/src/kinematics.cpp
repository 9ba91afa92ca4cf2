#include "amsys/model/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace amsys::model {

Pose end_effector_pose_body(const VehicleParams& params, double theta1, double theta2) {
  const ArmKinematics arm = arm_kinematics(params, theta1, theta2);
  return Pose{arm.end_effector, arm.link2_rotation};
}

Pose end_effector_pose(const VehicleParams& params, const Vec8& q) {
  const ArmKinematics arm = arm_kinematics(params, q);
  const Mat3 rb = body_rotation(q);
  // eq. (3) and eq. (4)
  return Pose{q.head<3>() + rb * arm.end_effector, rb * arm.link2_rotation};
}

Mat38 point_jacobian(const VehicleParams& params, const Vec8& q, const Vec3& r_b, int joints) {
  const ArmKinematics arm = arm_kinematics(params, q);
  const Mat3 rb = body_rotation(q);
  Mat38 j = Mat38::Zero();
  j.block<3, 3>(0, 0).setIdentity();
  j.block<3, 3>(0, 3) = -skew<double>(rb * r_b) * euler_rate_map_world(q);
  if (joints >= 1) j.col(kTheta1) = rb * arm.joint1_axis.cross(r_b - arm.joint1_origin);
  if (joints >= 2) j.col(kTheta2) = rb * arm.joint2_axis.cross(r_b - arm.joint2_origin);
  return j;
}

Mat38 angular_jacobian(const VehicleParams& params, const Vec8& q, int joints) {
  const ArmKinematics arm = arm_kinematics(params, q);
  const Mat3 rb = body_rotation(q);
  Mat38 j = Mat38::Zero();
  j.block<3, 3>(0, 3) = euler_rate_map_world(q);
  if (joints >= 1) j.col(kTheta1) = rb * arm.joint1_axis;
  if (joints >= 2) j.col(kTheta2) = rb * arm.joint2_axis;
  return j;
}

Mat68 end_effector_jacobian(const VehicleParams& params, const Vec8& q) {
  const ArmKinematics arm = arm_kinematics(params, q);
  Mat68 j;
  j.topRows<3>() = point_jacobian(params, q, arm.end_effector, 2);
  j.bottomRows<3>() = angular_jacobian(params, q, 2);
  return j;
}

Vec3 euler_zyx(const Mat3& r) {
  const double theta = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double psi = std::atan2(r(1, 0), r(0, 0));
  const double phi = std::atan2(r(2, 1), r(2, 2));
  return Vec3(psi, theta, phi);
}

}  // namespace amsys::model
