#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "amsys/planning/kinematics.hpp"

#ifdef AMSYS_HAVE_MODEL
#include "amsys/model/kinematics.hpp"
#include "amsys/model/params.hpp"
#endif

using namespace amsys::planning;

namespace {

constexpr double kPi = std::numbers::pi;

Vec6 random_reachable_zeta(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0);
  std::uniform_real_distribution<double> angle(-kPi + 1e-3, kPi - 1e-3);
  std::uniform_real_distribution<double> joint1(-1.4, 1.4);  // stays clear of cos θ1 = 0
  Vec6 z;
  z << pos(rng), pos(rng), pos(rng) + 2.0, angle(rng), joint1(rng), angle(rng);
  return z;
}

}  // namespace

TEST(PlanningKinematics, HangingArmIsStraightBelowTheBody) {
  const ArmGeometry arm;
  Vec6 z;
  z << 0.0, 0.0, 1.0, 0.0, 0.0, 0.0;
  const EndEffectorPose pose = hover_end_effector_pose(arm, z);
  EXPECT_NEAR((pose.position - Vec3(0.0, 0.0, 1.0 - 0.28)).norm(), 0.0, 1e-15);
  // x_e (approach axis) points down, y_e along −x_b, z_e along +y_b (docs/model.md §3.2 at θ = 0).
  EXPECT_NEAR((pose.rotation.col(0) - Vec3(0, 0, -1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((pose.rotation.col(1) - Vec3(-1, 0, 0)).norm(), 0.0, 1e-15);
}

TEST(PlanningKinematics, InverseOfForwardIsIdentityOnThousandRandomReachablePoses) {
  const ArmGeometry arm;
  std::mt19937_64 rng(42);
  double worst_zeta = 0.0, worst_pose = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Vec6 z = random_reachable_zeta(rng);
    const EndEffectorPose pose = hover_end_effector_pose(arm, z);
    const std::optional<Vec6> back = inverse_kinematics(arm, pose, z[kYaw]);
    ASSERT_TRUE(back.has_value()) << "pose " << i;
    worst_zeta = std::max(worst_zeta, (*back - z).cwiseAbs().maxCoeff());
    const EndEffectorPose again = hover_end_effector_pose(arm, *back);
    worst_pose = std::max({worst_pose, (again.position - pose.position).norm(),
                           (again.rotation - pose.rotation).norm()});
  }
  EXPECT_LT(worst_zeta, 1e-12);
  EXPECT_LT(worst_pose, 1e-12);
}

TEST(PlanningKinematics, YawIsUnwrappedTowardTheHint) {
  const ArmGeometry arm;
  Vec6 z;
  z << 0.1, 0.2, 1.0, 3.0, 0.2, -0.4;
  const EndEffectorPose pose = hover_end_effector_pose(arm, z);
  // A hint one turn away gives the same pose one turn away, not the principal value.
  const std::optional<Vec6> far = inverse_kinematics(arm, pose, 3.0 + 2.0 * kPi);
  ASSERT_TRUE(far.has_value());
  EXPECT_NEAR((*far)[kYaw], 3.0 + 2.0 * kPi, 1e-12);
  const std::optional<Vec6> near = inverse_kinematics(arm, pose, -3.0);
  ASSERT_TRUE(near.has_value());
  EXPECT_NEAR((*near)[kYaw], 3.0 - 2.0 * kPi, 1e-12);
  EXPECT_NEAR(((*near).head<3>() - z.head<3>()).norm(), 0.0, 1e-12);
}

TEST(PlanningKinematics, SingularAndNonRotationPosesAreRefused) {
  const ArmGeometry arm;
  Vec6 z;
  z << 0.0, 0.0, 1.0, 0.0, kPi / 2.0, 0.3;  // link 1 horizontal: cos θ1 = 0
  EXPECT_FALSE(inverse_kinematics(arm, hover_end_effector_pose(arm, z)).has_value());
  EndEffectorPose skewed = hover_end_effector_pose(arm, Vec6::Zero());
  skewed.rotation(0, 0) += 0.05;  // not orthonormal any more
  EXPECT_FALSE(inverse_kinematics(arm, skewed).has_value());
}

TEST(PlanningKinematics, RotationHelpersAgree) {
  const Mat3 r = rotation_zyx(0.3, -0.2, 0.1);
  EXPECT_NEAR((r.transpose() * r - Mat3::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(rotation_angle_between(r, r), 0.0, 1e-12);
  EXPECT_NEAR(rotation_angle_between(Mat3::Identity(), rot_z(0.7)), 0.7, 1e-14);
  EXPECT_NEAR(rotation_angle_between(Mat3::Identity(), rot_z(3.1)), 3.1, 1e-12);
  const Mat3 q = rotation_from_quaternion(std::cos(0.35), 0.0, 0.0, std::sin(0.35));
  EXPECT_NEAR((q - rot_z(0.7)).norm(), 0.0, 1e-15);
  EXPECT_THROW(rotation_from_quaternion(1.0, 1.0, 0.0, 0.0), std::invalid_argument);
}

#ifdef AMSYS_HAVE_MODEL
// The closed-form IK is only right if it inverts the model's own forward kinematics (DH table).
TEST(PlanningKinematics, InverseKinematicsInvertsTheModelsForwardKinematics) {
  const amsys::model::VehicleParams& params = amsys::model::default_vehicle_params();
  const ArmGeometry arm{params.d0, params.L1, params.L2};
  std::mt19937_64 rng(7);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Vec6 z = random_reachable_zeta(rng);
    amsys::model::Vec8 q;
    q << z[0], z[1], z[2], z[3], 0.0, 0.0, z[4], z[5];
    const amsys::model::Pose fk = amsys::model::end_effector_pose(params, q);
    EndEffectorPose pose;
    pose.position = fk.position;
    pose.rotation = fk.rotation;
    const std::optional<Vec6> back = inverse_kinematics(arm, pose, z[kYaw]);
    ASSERT_TRUE(back.has_value()) << "pose " << i;
    worst = std::max(worst, (*back - z).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
}
#endif
