#pragma once

#include <Eigen/Geometry>
#include <cmath>

#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

// Kinematics of the quadrotor + 2-link arm (paper eqs. 3-4, docs/model.md §3). The
// templates take any scalar with sin/cos found by argument-dependent lookup (double,
// Eigen::AutoDiffScalar) so that the dynamics can differentiate them exactly.
namespace amsys::model {

template <typename S>
using Vec3T = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3T = Eigen::Matrix<S, 3, 3>;

template <typename S>
Mat3T<S> skew(const Vec3T<S>& v) {
  Mat3T<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

// R_b = Rz(psi) Ry(theta) Rx(phi) (ZYX yaw-pitch-roll), body to world, from the angles' cosines
// and sines (for a caller that needs them for more than one matrix).
template <typename S>
Mat3T<S> body_rotation_cs(const S& cps, const S& sps, const S& cth, const S& sth, const S& cph,
                          const S& sph) {
  Mat3T<S> r;
  r << cps * cth, cps * sth * sph - sps * cph, cps * sth * cph + sps * sph,  //
      sps * cth, sps * sth * sph + cps * cph, sps * sth * cph - cps * sph,   //
      -sth, cth * sph, cth * cph;
  return r;
}

// R_b from the angles.
template <typename S>
Mat3T<S> body_rotation(const S& psi, const S& theta, const S& phi) {
  using std::cos;
  using std::sin;
  return body_rotation_cs<S>(cos(psi), sin(psi), cos(theta), sin(theta), cos(phi), sin(phi));
}

// T_b: world angular velocity omega = T_b [psi_dot, theta_dot, phi_dot] (docs/model.md §3.1).
template <typename S>
Mat3T<S> euler_rate_map_world(const S& psi, const S& theta) {
  using std::cos;
  using std::sin;
  const S cps = cos(psi), sps = sin(psi), cth = cos(theta), sth = sin(theta);
  Mat3T<S> t;
  t << S(0), -sps, cps * cth,  //
      S(0), cps, sps * cth,    //
      S(1), S(0), -sth;
  return t;
}

// Q_b = R_b^T T_b: body angular velocity omega_b = Q_b [psi_dot, theta_dot, phi_dot]; from the
// cosines and sines of theta and phi.
template <typename S>
Mat3T<S> euler_rate_map_body_cs(const S& cth, const S& sth, const S& cph, const S& sph) {
  Mat3T<S> q;
  q << -sth, S(0), S(1),     //
      cth * sph, cph, S(0),  //
      cth * cph, -sph, S(0);
  return q;
}

// Q_b from the angles.
template <typename S>
Mat3T<S> euler_rate_map_body(const S& theta, const S& phi) {
  using std::cos;
  using std::sin;
  return euler_rate_map_body_cs<S>(cos(theta), sin(theta), cos(phi), sin(phi));
}

// The arm expressed in the body frame Sigma_b for joint angles (theta1, theta2).
template <typename S>
struct ArmKinematicsT {
  Vec3T<S> joint1_origin;   // o_1^b = p^b_0
  Vec3T<S> joint1_axis;     // z_1^b = R^b_0 e3
  Vec3T<S> joint2_origin;   // o_2^b, origin of DH frame 1
  Vec3T<S> joint2_axis;     // z_2^b = R^b_1 e3
  Mat3T<S> link1_rotation;  // R^b_1
  Mat3T<S> link2_rotation;  // R^b_2 = R^b_e
  Vec3T<S> end_effector;    // p^b_eb, origin of DH frame 2
  Vec3T<S> link1_com;       // r_1
  Vec3T<S> link2_com;       // r_2
};

// One DH transform A = Rz(theta) Tz(d) Tx(a) Rx(alpha): rotation and translation.
template <typename S>
void dh_transform(const DhRow& row, const S& joint, Mat3T<S>& rot, Vec3T<S>& trans) {
  using std::cos;
  using std::sin;
  const S th = joint + row.theta_offset;
  const S c = cos(th), s = sin(th);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  rot << c, -s * ca, s * sa,  //
      s, c * ca, -c * sa,     //
      S(0), S(sa), S(ca);
  trans << c * row.a, s * row.a, S(row.d);
}

template <typename S>
ArmKinematicsT<S> arm_kinematics(const VehicleParams& p, const S& theta1, const S& theta2) {
  ArmKinematicsT<S> k;
  const Mat3T<S> r0 = p.base_rotation.template cast<S>();
  k.joint1_origin << S(0), S(0), S(-p.d0);
  k.joint1_axis = r0.col(2);
  Mat3T<S> a1r, a2r;
  Vec3T<S> a1t, a2t;
  dh_transform(p.dh[0], theta1, a1r, a1t);
  dh_transform(p.dh[1], theta2, a2r, a2t);
  k.link1_rotation = r0 * a1r;
  k.joint2_origin = k.joint1_origin + r0 * a1t;
  k.joint2_axis = k.link1_rotation.col(2);
  k.link2_rotation = k.link1_rotation * a2r;
  k.end_effector = k.joint2_origin + k.link1_rotation * a2t;
  // Link CoMs on the link's x axis, lc_i from joint i, i.e. (lc_i - a_i) from frame i's origin.
  k.link1_com = k.joint2_origin + k.link1_rotation.col(0) * S(p.lc1 - p.dh[0].a);
  k.link2_com = k.end_effector + k.link2_rotation.col(0) * S(p.lc2 - p.dh[1].a);
  return k;
}

using ArmKinematics = ArmKinematicsT<double>;

inline Mat3 body_rotation(const Vec8& q) {
  return body_rotation(q[kPsi], q[kTheta], q[kPhi]);
}
inline Mat3 euler_rate_map_world(const Vec8& q) {
  return euler_rate_map_world(q[kPsi], q[kTheta]);
}
inline Mat3 euler_rate_map_body(const Vec8& q) {
  return euler_rate_map_body(q[kTheta], q[kPhi]);
}
inline ArmKinematics arm_kinematics(const VehicleParams& p, const Vec8& q) {
  return arm_kinematics(p, q[kTheta1], q[kTheta2]);
}

struct Pose {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

// End-effector pose in the body frame: p^b_eb and R^b_e.
Pose end_effector_pose_body(const VehicleParams& params, double theta1, double theta2);
// End-effector pose in the world: p_e = p_b + R_b p^b_eb (eq. 3), R_e = R_b R^b_e (eq. 4).
Pose end_effector_pose(const VehicleParams& params, const Vec8& q);

// Geometric Jacobian of the end-effector point, world frame: [p_e_dot; omega_e] = J_e(q) q_dot.
// Rows 0-2 linear velocity, rows 3-5 angular velocity; columns ordered like q.
Mat68 end_effector_jacobian(const VehicleParams& params, const Vec8& q);

// Jacobians of a point fixed in a body (docs/model.md §3.3): `r_b` is its position in Sigma_b;
// `joints` says how many joints lie between Sigma_b and the body (0, 1 or 2).
Mat38 point_jacobian(const VehicleParams& params, const Vec8& q, const Vec3& r_b, int joints);
Mat38 angular_jacobian(const VehicleParams& params, const Vec8& q, int joints);

// ZYX Euler angles (psi, theta, phi) of a rotation matrix (inverse of body_rotation for
// |theta| < pi/2).
Vec3 euler_zyx(const Mat3& rotation);

}  // namespace amsys::model
