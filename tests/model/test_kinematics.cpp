#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "amsys/model/kinematics.hpp"

using namespace amsys::model;

namespace {

const VehicleParams& P() {
  return default_vehicle_params();
}

Vec8 random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), ang(-1.2, 1.2), yaw(-3.1, 3.1),
      joint(-1.5, 1.5);
  Vec8 q;
  q << pos(rng), pos(rng), pos(rng), yaw(rng), ang(rng), ang(rng), joint(rng), joint(rng);
  return q;
}

// The closed form of docs/model.md §3.2, written independently of the DH chain in the library.
Vec3 closed_form_position(double t1, double t2) {
  const double L1 = 0.07, L2 = 0.15, d0 = 0.06;
  return Vec3(-L2 * std::sin(t2), std::sin(t1) * (L1 + L2 * std::cos(t2)),
              -d0 - std::cos(t1) * (L1 + L2 * std::cos(t2)));
}
Mat3 closed_form_rotation(double t1, double t2) {
  const double c1 = std::cos(t1), s1 = std::sin(t1), c2 = std::cos(t2), s2 = std::sin(t2);
  Mat3 r;
  r << -s2, -c2, 0, s1 * c2, -s1 * s2, c1, -c1 * c2, c1 * s2, s1;
  return r;
}

}  // namespace

TEST(Kinematics, HangingArmAtOriginGivesHandComputedPose) {
  const Pose pose = end_effector_pose(P(), Vec8::Zero());
  EXPECT_TRUE(pose.position.isApprox(Vec3(0, 0, -0.28), 1e-12)) << pose.position.transpose();
  Mat3 r;
  r << 0, -1, 0, 0, 0, 1, -1, 0, 0;
  EXPECT_TRUE(pose.rotation.isApprox(r, 1e-12)) << pose.rotation;
}

TEST(Kinematics, ArmSwungSidewaysGivesHandComputedPose) {
  // theta1 = 90 deg: the arm points along +y_b, level with the joint-1 axis.
  Vec8 q = Vec8::Zero();
  q << 1, 2, 3, 0, 0, 0, std::numbers::pi / 2, 0;
  const Pose pose = end_effector_pose(P(), q);
  EXPECT_LT((pose.position - Vec3(1, 2.22, 2.94)).norm(), 1e-12) << pose.position.transpose();
  Mat3 r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_LT((pose.rotation - r).norm(), 1e-12) << pose.rotation;
}

TEST(Kinematics, YawedBodyWithElbowBentGivesHandComputedPose) {
  // psi = 90 deg, theta2 = 90 deg: link 2 points along -x_b, which the yaw turns to -y.
  Vec8 q;
  q << 0.5, -0.5, 1.0, std::numbers::pi / 2, 0, 0, 0, std::numbers::pi / 2;
  const Pose pose = end_effector_pose(P(), q);
  EXPECT_LT((pose.position - Vec3(0.5, -0.65, 0.87)).norm(), 1e-12) << pose.position.transpose();
  Mat3 r;
  r << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  EXPECT_LT((pose.rotation - r).norm(), 1e-12) << pose.rotation;
}

TEST(Kinematics, DhChainEqualsClosedFormEverywhere) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec8 q = random_q(rng);
    const Pose body = end_effector_pose_body(P(), q[kTheta1], q[kTheta2]);
    EXPECT_LT((body.position - closed_form_position(q[kTheta1], q[kTheta2])).norm(), 1e-14);
    EXPECT_LT((body.rotation - closed_form_rotation(q[kTheta1], q[kTheta2])).norm(), 1e-14);
    const Pose world = end_effector_pose(P(), q);
    const Mat3 rb = body_rotation(q);
    EXPECT_LT((world.position - (q.head<3>() + rb * body.position)).norm(), 1e-14);
    EXPECT_LT((world.rotation - rb * body.rotation).norm(), 1e-14);
  }
}

TEST(Kinematics, JointAxesAndOriginsMatchControlMd) {
  const double t1 = 0.4, t2 = -0.3;
  const ArmKinematics arm = arm_kinematics(P(), t1, t2);
  EXPECT_LT((arm.joint1_axis - Vec3(1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((arm.joint2_axis - Vec3(0, std::cos(t1), std::sin(t1))).norm(), 1e-15);
  EXPECT_LT((arm.joint1_origin - Vec3(0, 0, -0.06)).norm(), 1e-15);
  EXPECT_LT((arm.joint2_origin - Vec3(0, 0.07 * std::sin(t1), -0.06 - 0.07 * std::cos(t1))).norm(),
            1e-15);
  // CoMs lie on the links at lc1 = 0.05 and lc2 = 0.10 from their joints.
  EXPECT_NEAR((arm.link1_com - arm.joint1_origin).norm(), 0.05, 1e-15);
  EXPECT_NEAR((arm.link2_com - arm.joint2_origin).norm(), 0.10, 1e-15);
  EXPECT_NEAR((arm.end_effector - arm.link2_com).norm(), 0.05, 1e-15);
}

TEST(Kinematics, BodyRotationIsZyxAndOrthonormal) {
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200; ++i) {
    const Vec8 q = random_q(rng);
    const Mat3 r = body_rotation(q);
    EXPECT_LT((r * r.transpose() - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    const Mat3 zyx =
        (Eigen::AngleAxisd(q[kPsi], Vec3::UnitZ()) * Eigen::AngleAxisd(q[kTheta], Vec3::UnitY()) *
         Eigen::AngleAxisd(q[kPhi], Vec3::UnitX()))
            .toRotationMatrix();
    EXPECT_LT((r - zyx).norm(), 1e-14);
    EXPECT_LT((euler_zyx(r) - q.segment<3>(kPsi)).norm(), 1e-12);
    EXPECT_LT((euler_rate_map_body(q) - r.transpose() * euler_rate_map_world(q)).norm(), 1e-14);
  }
}

TEST(Kinematics, EulerRateMapGivesAngularVelocityOfRb) {
  // S(omega) = R_dot R^T, with R_dot by central differences along the Euler rates.
  std::mt19937_64 rng(3);
  const double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const Vec8 q = random_q(rng);
    const Vec8 qd = random_q(rng);
    const Mat3 rdot = (body_rotation(Vec8(q + h * qd)) - body_rotation(Vec8(q - h * qd))) / (2 * h);
    const Mat3 w = rdot * body_rotation(q).transpose();
    const Vec3 omega(w(2, 1), w(0, 2), w(1, 0));
    EXPECT_LT((omega - euler_rate_map_world(q) * qd.segment<3>(kPsi)).norm(), 1e-8);
  }
}

TEST(Kinematics, EndEffectorJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(4);
  const double h = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const Vec8 q = random_q(rng);
    const Vec8 qd = random_q(rng);
    const Pose plus = end_effector_pose(P(), Vec8(q + h * qd));
    const Pose minus = end_effector_pose(P(), Vec8(q - h * qd));
    const Vec3 v = (plus.position - minus.position) / (2 * h);
    const Mat3 w =
        (plus.rotation - minus.rotation) / (2 * h) * end_effector_pose(P(), q).rotation.transpose();
    const Vec3 omega(w(2, 1), w(0, 2), w(1, 0));
    const Eigen::Matrix<double, 6, 1> twist = end_effector_jacobian(P(), q) * qd;
    EXPECT_LT((twist.head<3>() - v).norm(), 1e-8);
    EXPECT_LT((twist.tail<3>() - omega).norm(), 1e-8);
  }
}
