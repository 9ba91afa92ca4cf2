#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "amsys/model/dynamics.hpp"
#include "amsys/model/plant.hpp"
#include "model_test_util.hpp"

using namespace amsys::model;
using amsys::model::testing::random_q;
using amsys::model::testing::random_qd;
using amsys::model::testing::random_u;

namespace {

const VehicleParams& P() {
  return default_vehicle_params();
}

Vec8 hover_q() {
  return (Vec8() << 0, 0, 1, 0, 0, 0, 0, 0).finished();
}

// d/dt M along q' by central differences (independent of the library's derivatives).
Mat8 mdot_by_differences(const Vec8& q, const Vec8& qd, bool payload) {
  const double h = 1e-6;
  return (mass_matrix(P(), Vec8(q + h * qd), payload) -
          mass_matrix(P(), Vec8(q - h * qd), payload)) /
         (2 * h);
}

// Generalized force of the rotor forces and moments and the servo torques, by virtual work from
// the point and angular Jacobians (Newton-Euler), with no use of N, H or B.
Vec8 generalized_force_direct(const Vec8& q, const Vec6& u, const ActuatorGains& g) {
  const VehicleParams& p = P();
  const Mat3 rb = body_rotation(q);
  const ArmKinematics arm = arm_kinematics(p, q);
  Vec8 tau = Vec8::Zero();
  const Mat38 jw_body = angular_jacobian(p, q, 0);
  const double spin[4] = {+1, -1, +1, -1};
  const Vec3 rotor_at[4] = {Vec3(p.d, 0, 0), Vec3(0, -p.d, 0), Vec3(-p.d, 0, 0), Vec3(0, p.d, 0)};
  for (int j = 0; j < 4; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    const double f = g.thrust_efficiency[js] * u[j];
    const Vec3 force_world = rb * Vec3(0, 0, f);  // thrust along z_b at the rotor hub
    const Vec3 drag_world = rb * Vec3(0, 0, spin[j] * p.gamma[js] * g.drag_ratio_gain[js] * f);
    tau += point_jacobian(p, q, rotor_at[j], 0).transpose() * force_world;
    tau += jw_body.transpose() * drag_world;
  }
  // A servo turns its link one way and the link it sits on (or the body) the other way.
  const Vec3 axis1 = rb * arm.joint1_axis, axis2 = rb * arm.joint2_axis;
  const double t1 = p.ktau[0] * g.torque_efficiency[0] * u[4];
  const double t2 = p.ktau[1] * g.torque_efficiency[1] * u[5];
  tau += angular_jacobian(p, q, 1).transpose() * (t1 * axis1) - jw_body.transpose() * (t1 * axis1);
  tau += angular_jacobian(p, q, 2).transpose() * (t2 * axis2) -
         angular_jacobian(p, q, 1).transpose() * (t2 * axis2);
  return tau;
}

}  // namespace

TEST(Dynamics, MassMatrixIsSymmetricPositiveDefiniteOnTenThousandConfigurations) {
  std::mt19937_64 rng(11);
  double min_eig = 1e9;
  for (int i = 0; i < 10000; ++i) {
    const Vec8 q = random_q(rng);
    const bool payload = (i % 2) == 1;
    const Mat8 m = mass_matrix(P(), q, payload);
    ASSERT_EQ(m, m.transpose()) << "q = " << q.transpose();
    const double e =
        Eigen::SelfAdjointEigenSolver<Mat8>(m, Eigen::EigenvaluesOnly).eigenvalues()[0];
    ASSERT_GT(e, 0.0) << "q = " << q.transpose();
    min_eig = std::min(min_eig, e);
  }
  // docs/model.md §4: observed minimum 2.3e-4 on these configurations.
  EXPECT_GT(min_eig, 1e-4);
}

TEST(Dynamics, MassMatrixTranslationBlockIsTotalMassAndDependsOnlyOnAngles) {
  std::mt19937_64 rng(12);
  for (int i = 0; i < 100; ++i) {
    Vec8 q = random_q(rng);
    const Mat8 m = mass_matrix(P(), q, true);
    EXPECT_LT((m.topLeftCorner<3, 3>() - 1.35 * Mat3::Identity()).norm(), 1e-14);
    q.head<3>() = random_q(rng).head<3>();
    EXPECT_LT((mass_matrix(P(), q, true) - m).norm(), 1e-14);
  }
  // At q = 0 (arm hanging) M is not diagonal: the arm's CoMs hang below the body origin, so
  // translation couples with pitch/roll and with the joints. Hand-computed entries:
  const Mat8 m0 = mass_matrix(P(), Vec8::Zero(), false);
  const double m1 = 0.060, m2 = 0.085, d0 = 0.06, L1 = 0.07, lc1 = 0.05, lc2 = 0.10;
  const double first_moment = m1 * (d0 + lc1) + m2 * (d0 + L1 + lc2);  // sum m_i h_i = 0.02615
  EXPECT_NEAR(m0(kX, kTheta), -first_moment, 1e-15);  // pitching swings the arm towards -x
  EXPECT_NEAR(m0(kY, kPhi), first_moment, 1e-15);     // rolling swings it towards +y
  EXPECT_NEAR(m0(kY, kTheta1), m1 * lc1 + m2 * (L1 + lc2), 1e-15);
  EXPECT_NEAR(m0(kX, kTheta2), -m2 * lc2, 1e-15);
  EXPECT_NEAR(m0(kPsi, kPsi), 0.020 + 1.5e-5 + 1.5e-5,
              1e-15);  // Izz0 + hanging links about their long x
  const double pitch =
      0.0105 + 4.0e-5 + 1.6e-4 + m1 * std::pow(d0 + lc1, 2) + m2 * std::pow(d0 + L1 + lc2, 2);
  EXPECT_NEAR(m0(kTheta, kTheta), pitch, 1e-15);  // about 0.016 (docs/model.md §4)
  EXPECT_NEAR(m0(kTheta1, kTheta1), 4.0e-5 + 1.6e-4 + m1 * lc1 * lc1 + m2 * std::pow(L1 + lc2, 2),
              1e-15);
  EXPECT_NEAR(m0(kTheta2, kTheta2), 1.6e-4 + m2 * lc2 * lc2, 1e-15);
  EXPECT_NEAR(m0(kZ, kZ), 1.2, 1e-15);
  EXPECT_EQ(m0.row(kZ).tail<5>().norm(), 0.0);  // nothing moves vertically at first order
}

TEST(Dynamics, MdotMinusTwoCIsSkewSymmetric) {
  std::mt19937_64 rng(13);
  for (int i = 0; i < 500; ++i) {
    const Vec8 q = random_q(rng), qd = random_qd(rng), x = random_qd(rng);
    const bool payload = (i % 2) == 0;
    DynamicsTerms t;
    evaluate_dynamics(P(), q, qd, payload, {}, t);
    const Mat8 mdot = mdot_by_differences(q, qd, payload);
    const double scale = mdot.norm() * x.squaredNorm();
    EXPECT_LT(std::abs(x.dot((mdot - 2.0 * t.C) * x)) / scale, 1e-8);
    // The exact Mdot of the library agrees with the differences, and is exactly skew with C.
    EXPECT_LT((t.Mdot - mdot).norm() / mdot.norm(), 1e-8);
    EXPECT_LT(((t.Mdot - 2.0 * t.C) + (t.Mdot - 2.0 * t.C).transpose()).norm(), 1e-14);
  }
}

TEST(Dynamics, CoriolisVectorByNewtonEulerEqualsChristoffelForm) {
  std::mt19937_64 rng(14);
  for (int i = 0; i < 500; ++i) {
    const Vec8 q = random_q(rng), qd = random_qd(rng, 4.0);
    const bool payload = (i % 2) == 0;
    DynamicsTerms t;
    evaluate_dynamics(P(), q, qd, payload, {}, t);
    const Vec8 ne = coriolis_vector(P(), q, qd, payload);
    EXPECT_LT((ne - t.Cqd).norm(), 1e-12 * (1.0 + t.Cqd.norm()));
    EXPECT_LT((coriolis_vector_christoffel(P(), q, qd, payload) - t.Cqd).norm(),
              1e-12 * (1.0 + t.Cqd.norm()));
  }
}

// docs/model.md §8.1: the one-pass evaluation the plant integrates against M^-1 (tau - C q' - G)
// from mass_matrix, coriolis_vector (the dual-number Newton-Euler) and gravity_vector, and its
// input form against input_matrix and wrench_generalized_force.
TEST(Dynamics, OnePassForwardDynamicsEqualsTheSeparateTerms) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> eff(0.3, 1.0), drag(0.5, 1.5), wrench(-2.0, 2.0);
  VehicleParams p = P();
  p.payload_mass = 0.15;
  const DynamicsConstants c = dynamics_constants(p);
  double worst = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const Vec8 q = random_q(rng), qd = random_qd(rng, 4.0);
    const bool payload = (i % 2) == 0;
    const Vec8 tau = random_qd(rng, 3.0);
    const Mat8 m = mass_matrix(p, q, payload);
    const Vec8 bias = coriolis_vector(p, q, qd, payload) + gravity_vector(p, q, payload);
    const Vec8 expected = m.llt().solve(tau - bias);
    const Vec8 got = forward_dynamics_tau(c, q, qd, tau, payload);
    const double err = (got - expected).norm() / (1.0 + expected.norm());
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-12) << "q = " << q.transpose() << ", qd = " << qd.transpose();

    ActuatorGains g;
    for (auto& v : g.thrust_efficiency) v = eff(rng);
    for (auto& v : g.drag_ratio_gain) v = drag(rng);
    for (auto& v : g.torque_efficiency) v = eff(rng);
    const Vec6 u = random_u(rng);
    const Vec3 f(wrench(rng), wrench(rng), wrench(rng));
    const Vec3 t(0.1 * wrench(rng), 0.1 * wrench(rng), 0.1 * wrench(rng));
    const Vec8 tau_u = input_matrix(p, q, g) * u + wrench_generalized_force(q, f, t);
    const Vec8 expected_u = m.llt().solve(tau_u - bias);
    const Vec8 got_u = forward_dynamics_nu(c, q, qd, input_matrix_n(p, g) * u, f, t, payload);
    EXPECT_LT((got_u - expected_u).norm(), 1e-12 * (1.0 + expected_u.norm()))
        << "q = " << q.transpose();
  }
  RecordProperty("worst_relative_error", (::testing::Message() << worst).GetString());
}

TEST(Dynamics, GravityIsGradientOfPotentialEnergy) {
  std::mt19937_64 rng(15);
  const double h = 1e-6;
  for (int i = 0; i < 500; ++i) {
    const Vec8 q = random_q(rng);
    const bool payload = (i % 2) == 0;
    const Vec8 g = gravity_vector(P(), q, payload);
    Vec8 fd;
    for (int k = 0; k < 8; ++k) {
      Vec8 e = Vec8::Zero();
      e[k] = h;
      fd[k] = (potential_energy(P(), Vec8(q + e), payload) -
               potential_energy(P(), Vec8(q - e), payload)) /
              (2 * h);
    }
    EXPECT_LT((g - fd).norm() / g.norm(), 1e-8) << "q = " << q.transpose();
  }
}

TEST(Dynamics, HoverWithArmHangingNeedsQuarterOfTheWeightPerRotor) {
  const VehicleParams& p = P();
  for (const bool payload : {false, true}) {
    const double m_tot = total_mass(p, payload);
    Vec8 expected_g = Vec8::Zero();
    expected_g[kZ] = m_tot * p.g;
    EXPECT_LT((gravity_vector(p, hover_q(), payload) - expected_g).norm(), 1e-12);
    const Vec6 u = hover_inputs(p, payload);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(u[j], m_tot * p.g / 4.0, 1e-12);
    EXPECT_NEAR(u[4], 0.0, 1e-12);
    EXPECT_NEAR(u[5], 0.0, 1e-12);
    EXPECT_LT(forward_dynamics(p, hover_q(), Vec8::Zero(), u, payload).norm(), 1e-9);
  }
  EXPECT_NEAR(hover_inputs(p, false)[0], 2.943, 5e-4);
  EXPECT_NEAR(hover_inputs(p, true)[0], 3.311, 5e-4);
}

TEST(Dynamics, ZeroInputGivesFreeFallAtMinusG) {
  std::mt19937_64 rng(16);
  for (int i = 0; i < 200; ++i) {
    const Vec8 q = random_q(rng);
    Vec8 expected = Vec8::Zero();
    expected[kZ] = -P().g;
    // At rest every coordinate is free of forces except through gravity: the whole vehicle
    // translates down at g, whatever its attitude and arm pose.
    EXPECT_LT((forward_dynamics(P(), q, Vec8::Zero(), Vec6::Zero(), i % 2 == 0) - expected).norm(),
              1e-9);
    // Moving and tumbling, the centre of mass still accelerates at -g: d/dt (M.row(0..2) q') = -m g
    // e3 is checked through momentum in test_plant; here the z row of M q'' + C q' + G = 0.
    const Vec8 qd = random_qd(rng);
    const bool payload = i % 2 == 0;
    const Vec8 qdd = forward_dynamics(P(), q, qd, Vec6::Zero(), payload);
    DynamicsTerms t;
    evaluate_dynamics(P(), q, qd, payload, {}, t);
    const Vec3 momentum_rate = t.M.topRows<3>() * qdd + t.Mdot.topRows<3>() * qd;
    EXPECT_LT((momentum_rate - Vec3(0, 0, -total_mass(P(), payload) * P().g)).norm(), 1e-9);
  }
}

TEST(Dynamics, ThirtyPercentLossOnRotor1AtHoverGivesTheMomentsNPredicts) {
  const VehicleParams& p = P();
  const Vec6 u = hover_inputs(p, false);
  const double f = total_mass(p, false) * p.g / 4.0;  // 2.943 N
  ActuatorGains faulty;
  faulty.thrust_efficiency[0] = 0.7;
  const Vec8 tau = input_matrix(p, hover_q(), faulty) * u;
  // Rotor 1 sits at +x_b: losing 0.3 F there leaves a nose-up moment +0.3 d F about y_b (theta
  // row) and, as rotor 1 spins with +gamma, a yaw moment -0.3 gamma F (psi row); no roll.
  EXPECT_NEAR(tau[kZ], 3.7 * f, 1e-12);
  EXPECT_NEAR(tau[kTheta], 0.3 * p.d * f, 1e-12);
  EXPECT_NEAR(tau[kPsi], -0.3 * p.gamma[0] * f, 1e-12);
  EXPECT_NEAR(tau[kPhi], 0.0, 1e-12);
  EXPECT_NEAR(tau[kTheta], 0.18541, 1e-4);
  EXPECT_NEAR(tau[kPsi], -0.014128, 1e-5);
  // N (eq. 6) read in the paper's row order predicts the same numbers at hover.
  const Vec8 n_u = input_matrix_n(p, faulty) * u;
  EXPECT_NEAR(n_u[kTheta], tau[kTheta], 1e-12);
  EXPECT_NEAR(n_u[kPsi], tau[kPsi], 1e-12);
  const Vec3 m_b = body_moment(p, u, faulty);
  EXPECT_NEAR(m_b.y(), 0.3 * p.d * f, 1e-12);
  EXPECT_NEAR(m_b.z(), -0.3 * p.gamma[0] * f, 1e-12);
  // And the vehicle answers with pitch-up and negative yaw acceleration, and sinks.
  const Vec8 qdd = forward_dynamics(p, hover_q(), Vec8::Zero(), u, false, faulty);
  EXPECT_GT(qdd[kTheta], 1.0);
  EXPECT_LT(qdd[kPsi], -0.1);
  EXPECT_LT(qdd[kZ], -0.5);
  EXPECT_NEAR(qdd[kPhi], 0.0, 1e-9);
}

TEST(Dynamics, InputMatrixEqualsVirtualWorkOfEachRotorAtTiltedYawedAttitude) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> eff(0.3, 1.0), drag(0.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    Vec8 q = random_q(rng);
    if (i == 0) q << 0.3, -0.2, 1.5, 0.9, 0.35, -0.45, 0.6, -0.8;
    const Vec6 u = random_u(rng);
    ActuatorGains g;
    if (i % 2 == 1) {
      for (auto& v : g.thrust_efficiency) v = eff(rng);
      for (auto& v : g.drag_ratio_gain) v = drag(rng);
      for (auto& v : g.torque_efficiency) v = eff(rng);
    }
    const Vec8 direct = generalized_force_direct(q, u, g);
    const Vec8 b_u = input_matrix(P(), q, g) * u;
    EXPECT_LT((b_u - direct).norm(), 1e-12 * (1.0 + direct.norm())) << "q = " << q.transpose();
  }
}

TEST(Dynamics, LiteralHTimesNPutsRollMomentOnYawRowAndIsWrong) {
  // docs/model.md §7.2: the product H N of eq. (7) with N's rows in the paper's order is only right
  // at hover. Show that the library's order fix is what makes B agree with virtual work.
  Vec8 q;
  q << 0, 0, 1, 0.9, 0.35, -0.45, 0, 0;
  Vec6 u;
  u << 3.5, 2.0, 2.5, 3.0, 0, 0;
  const Mat86 n = input_matrix_n(P());
  Mat86 literal = Mat86::Zero();
  const Mat3 rb = body_rotation(q);
  literal.topRows<3>() = rb * n.topRows<3>();
  literal.middleRows<3>(kPsi) = euler_rate_map_world(q).transpose() * rb * n.middleRows<3>(kPsi);
  literal.bottomRows<2>() = n.bottomRows<2>();
  const Vec8 direct = generalized_force_direct(q, u, {});
  EXPECT_GT((literal * u - direct).norm(), 0.05);
  EXPECT_LT((input_matrix(P(), q) * u - direct).norm(), 1e-12);
}

TEST(Dynamics, PowerBalanceEnergyRateEqualsInputPower) {
  // dE/dt = q'^T B u along the motion (M_dot - 2C skew, G = dV/dq).
  std::mt19937_64 rng(18);
  const double h = 1e-5;
  for (int i = 0; i < 200; ++i) {
    const Vec8 q = random_q(rng), qd = random_qd(rng);
    const Vec6 u = random_u(rng);
    const bool payload = i % 2 == 0;
    const Vec8 qdd = forward_dynamics(P(), q, qd, u, payload);
    const double rate = (energy(P(), Vec8(q + h * qd), Vec8(qd + h * qdd), payload) -
                         energy(P(), Vec8(q - h * qd), Vec8(qd - h * qdd), payload)) /
                        (2 * h);
    const double power = qd.dot(input_matrix(P(), q) * u);
    EXPECT_NEAR(rate, power, 1e-6 * (1.0 + std::abs(power)));
  }
}

TEST(Dynamics, KineticEnergyEqualsSumOverBodies) {
  std::mt19937_64 rng(19);
  for (int i = 0; i < 200; ++i) {
    const Vec8 q = random_q(rng), qd = random_qd(rng);
    double sum = 0.0;
    for (const BodyState& b : body_states(P(), q, qd, true)) {
      sum += 0.5 * b.mass * b.velocity.squaredNorm() +
             0.5 * b.angular_velocity.dot(b.inertia_world * b.angular_velocity);
    }
    EXPECT_NEAR(kinetic_energy(P(), q, qd, true), sum, 1e-12 * (1.0 + sum));
  }
}

TEST(Dynamics, RotorThrustAndDragFollowEquationsOneAndTwo) {
  const VehicleParams& p = P();
  const double omega = 600.0;
  EXPECT_DOUBLE_EQ(rotor_thrust(p.kf[0], omega), 9.9865e-6 * 360000.0);
  EXPECT_DOUBLE_EQ(rotor_drag_moment(p.km[0], omega), 1.598e-7 * 360000.0);
  EXPECT_NEAR(rotor_drag_moment(p.km[0], omega) / rotor_thrust(p.kf[0], omega), p.gamma[0], 1e-15);
  EXPECT_NEAR(rotor_speed_for_thrust(p.kf[0], rotor_thrust(p.kf[0], omega)), omega, 1e-9);
  EXPECT_NEAR(rotor_speeds(p, hover_inputs(p, false))[2], std::sqrt(2.943 / 9.9865e-6), 0.1);
  EXPECT_EQ(rotor_speed_for_thrust(p.kf[0], -1.0), 0.0);
}
