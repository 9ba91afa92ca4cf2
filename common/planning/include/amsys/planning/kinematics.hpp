#pragma once

#include <Eigen/Core>
#include <optional>

namespace amsys::planning {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// ζ = [x, y, z, ψ, θ1, θ2]: the six coordinates the planner commands (docs/control.md §1).
enum ZetaAxis : int { kX = 0, kY = 1, kZ = 2, kYaw = 3, kJoint1 = 4, kJoint2 = 5 };

// The arm geometry the closed-form IK needs (docs/model.md §3.2: Σb origin → joint-1 axis along
// −z_b, joint 1 → joint 2, joint 2 → end-effector point). Built from the vehicle parameters.
struct ArmGeometry {
  double base_offset_m = 0.06;  // d0
  double link1_m = 0.07;        // L1
  double link2_m = 0.15;        // L2
};

// An end-effector pose in the world frame: position of the end-effector point and R_e (columns are
// the end-effector axes in world coordinates; x_e is the approach axis).
struct EndEffectorPose {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

Mat3 rot_z(double angle);
// R = Rz(yaw) Ry(pitch) Rx(roll) (docs/architecture.md, "Conventions").
Mat3 rotation_zyx(double yaw, double pitch, double roll);
// Rotation from a quaternion [w, x, y, z]; throws std::invalid_argument unless its norm is 1 to
// 1e-6.
Mat3 rotation_from_quaternion(double w, double x, double y, double z);
// The rotation angle of Ra^T Rb in [0, π] (geodesic distance between two orientations).
double rotation_angle_between(const Mat3& ra, const Mat3& rb);

// Arm pose in the body frame (closed form of docs/model.md §3.2).
Vec3 arm_position_in_body(const ArmGeometry& arm, double theta1, double theta2);  // p^b_eb
Mat3 arm_rotation_in_body(double theta1, double theta2);                          // R^b_e

// End-effector pose at hover attitude (θ = φ = 0) for ζ (paper eqs. 3-4 with R_b = Rz(ψ)).
EndEffectorPose hover_end_effector_pose(const ArmGeometry& arm, const Vec6& zeta);

// Point-to-point IK (docs/control.md §2.7), branch cos θ1 > 0. The yaw is the 2π-equivalent closest
// to `yaw_hint` so that a move never spins the long way round. The result is checked by the forward
// kinematics: nullopt when the pose is within `singular_margin` of cos θ1 = 0 or the FK residual
// exceeds 1e-9 (a rotation that is not orthonormal).
std::optional<Vec6> inverse_kinematics(const ArmGeometry& arm, const EndEffectorPose& pose,
                                       double yaw_hint = 0.0, double singular_margin = 1e-6);

}  // namespace amsys::planning
