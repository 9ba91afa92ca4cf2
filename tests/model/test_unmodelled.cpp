// The plant's unmodelled dynamics (docs/model.md §16): actuator lag, sensor and command delay,
// external wrenches. Each is checked against its definition; with all off the plant is the one of
// test_plant.cpp (the bit-identical lockstep runs check that end to end).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "amsys/model/dynamics.hpp"
#include "amsys/model/kinematics.hpp"
#include "amsys/model/plant.hpp"

using namespace amsys::model;

namespace {

const VehicleParams& P() {
  return default_vehicle_params();
}

PlantOptions quiet() {
  PlantOptions o;
  o.noise = false;
  return o;
}

}  // namespace

TEST(UnmodelledDynamics, RotorLagFollowsItsFirstOrderStepResponseUpAndDown) {
  PlantOptions o = quiet();
  o.lag.rotor_up_s = 0.025;
  o.lag.rotor_down_s = 0.050;
  o.lag.servo_s = 0.010;
  PlantCore plant(P(), o);
  const Vec6 hover = hover_inputs(P(), false);
  Vec6 u = hover;
  u[0] += 1.0;  // rotor 1 up by 1 N
  u[1] -= 1.0;  // rotor 2 down by 1 N
  u[4] = 0.05;  // joint 1 torque step
  for (int k = 1; k <= 40; ++k) {
    const PlantSample& s = plant.step(u);
    const double t = k * o.dt;
    EXPECT_NEAR(s.u_clipped[0], hover[0] + 1.0 * (1.0 - std::exp(-t / 0.025)), 1e-12) << k;
    EXPECT_NEAR(s.u_clipped[1], hover[1] - 1.0 * (1.0 - std::exp(-t / 0.050)), 1e-12) << k;
    EXPECT_NEAR(s.u_clipped[4], hover[4] + (0.05 - hover[4]) * (1.0 - std::exp(-t / 0.010)), 1e-12)
        << k;
    EXPECT_DOUBLE_EQ(s.u_clipped[2], hover[2]);  // untouched rotors stay where they were
  }
  // After 25 ms up: 63 % of the step, not more.
  const double after = plant.last().u_clipped[0] - hover[0];
  EXPECT_GT(after, 0.75);
  EXPECT_LT(after, 0.85);
}

TEST(UnmodelledDynamics, WithoutLagTheCommandActsAtOnce) {
  PlantCore plant(P(), quiet());
  Vec6 u = hover_inputs(P(), false);
  u[0] += 0.5;
  EXPECT_DOUBLE_EQ(plant.step(u).u_clipped[0], u[0]);
}

TEST(UnmodelledDynamics, CommandDelayActsExactlyNStepsLater) {
  for (const int n : {1, 3, 7}) {
    PlantOptions o = quiet();
    o.command_delay_steps = n;
    PlantCore plant(P(), o);
    const Vec6 hover = hover_inputs(P(), false);
    std::vector<Vec6> given;
    for (int k = 0; k < 20; ++k) {
      Vec6 u = hover;
      u[0] += 0.01 * (k + 1);  // a different command every step
      given.push_back(u);
      const PlantSample& s = plant.step(u);
      const Vec6 expected = k >= n ? given[static_cast<std::size_t>(k - n)] : hover;
      EXPECT_EQ(s.u_clipped, clip_to_limits(P(), expected)) << "delay " << n << " step " << k;
      EXPECT_EQ(s.u_commanded, u);  // what arrived is reported as it arrived
    }
  }
}

TEST(UnmodelledDynamics, SensorDelayGivesTheSampleOfNStepsEarlier) {
  for (const int n : {1, 2, 5}) {
    PlantOptions o = quiet();
    o.sensor_delay_steps = n;
    o.qd0[kX] = 0.5;  // moving, so that every step's q differs
    PlantCore plant(P(), o);
    std::vector<Vec8> truth{plant.last().q_true};
    EXPECT_EQ(plant.last().q_measured, truth[0]);
    const Vec6 hover = hover_inputs(P(), false);
    for (int k = 1; k <= 15; ++k) {
      const PlantSample& s = plant.step(hover);
      truth.push_back(s.q_true);
      const Vec8 expected = truth[static_cast<std::size_t>(std::max(0, k - n))];
      EXPECT_EQ(s.q_measured, expected) << "delay " << n << " step " << k;
    }
  }
}

TEST(UnmodelledDynamics, DelayedNoisyMeasurementIsTheUndelayedSequenceShifted) {
  PlantOptions plain;  // noise on
  PlantOptions delayed = plain;
  delayed.sensor_delay_steps = 3;
  PlantCore a(P(), plain), b(P(), delayed);
  const Vec6 hover = hover_inputs(P(), false);
  std::vector<Vec8> undelayed{a.last().q_measured};
  for (int k = 1; k <= 10; ++k) {
    undelayed.push_back(a.step(hover).q_measured);
    const Vec8 m = b.step(hover).q_measured;
    EXPECT_EQ(m, undelayed[static_cast<std::size_t>(std::max(0, k - 3))]) << k;
  }
}

TEST(UnmodelledDynamics, WrenchShapeIsATrapezoidWithCosineRamps) {
  ExternalWrench w;
  w.start_s = 1.0;
  w.rise_s = 0.2;
  w.hold_s = 0.5;
  w.fall_s = 0.4;
  EXPECT_EQ(w.shape(0.99), 0.0);
  EXPECT_NEAR(w.shape(1.1), 0.5, 1e-12);  // half way up a 1 - cos ramp
  EXPECT_EQ(w.shape(1.2), 1.0);
  EXPECT_EQ(w.shape(1.69), 1.0);
  EXPECT_NEAR(w.shape(1.9), 0.5, 1e-12);  // half way down
  EXPECT_EQ(w.shape(2.2), 0.0);
  ExternalWrench step;  // defaults: a step that stays
  step.start_s = 0.5;
  EXPECT_EQ(step.shape(0.49), 0.0);
  EXPECT_EQ(step.shape(0.5), 1.0);
  EXPECT_EQ(step.shape(1e6), 1.0);
}

TEST(UnmodelledDynamics, WrenchForceIsInTheWorldFrameAndTorqueAboutTheBodyAxes) {
  // Yawed by 90 degrees and pitched: body x is neither world x nor world y.
  Vec8 q = Vec8::Zero();
  q[kZ] = 1.0;
  q[kPsi] = std::numbers::pi / 2;
  q[kTheta] = 0.2;
  const Vec3 f(1.0, 0.0, 0.0);
  const Vec8 g = wrench_generalized_force(q, f, Vec3::Zero());
  EXPECT_EQ(g[kX], 1.0);  // world x, whatever the attitude
  EXPECT_EQ(g[1], 0.0);
  EXPECT_EQ(g.tail<5>().norm(), 0.0);
  // A torque about the body axes enters the Euler rows through Q_b^T (as the rotors' moments).
  const Vec3 m(0.1, -0.2, 0.3);
  const Vec8 h = wrench_generalized_force(q, Vec3::Zero(), m);
  const Vec3 expected = euler_rate_map_body(q).transpose() * m;
  EXPECT_NEAR((h.segment<3>(kPsi) - expected).norm(), 0.0, 1e-15);
  EXPECT_EQ(h.head<3>().norm(), 0.0);
  // At level attitude a torque about z_b is a torque on psi alone, about x_b on phi alone.
  const Vec8 level = wrench_generalized_force(Vec8::Zero(), Vec3::Zero(), Vec3(0.0, 0.0, 0.3));
  EXPECT_NEAR(level[kPsi], 0.3, 1e-15);
  EXPECT_NEAR(level[kTheta], 0.0, 1e-15);
  EXPECT_NEAR(level[kPhi], 0.0, 1e-15);
}

TEST(UnmodelledDynamics, PlantAcceleratesByTheWrenchThroughTheMassMatrix) {
  Vec8 q = Vec8::Zero();
  q[kZ] = 1.0;
  q[kPsi] = 0.7;
  q[kTheta] = 0.1;
  q[kPhi] = -0.15;
  q[kTheta1] = 0.3;
  PlantOptions o = quiet();
  o.dt = 1e-5;  // one tiny step: the velocity change is h times the acceleration
  o.q0 = q;
  ExternalWrench w;
  w.force_world = Vec3(0.8, -0.4, 0.2);
  w.torque_body = Vec3(0.01, 0.02, -0.03);
  PlantOptions with = o;
  with.wrenches.push_back(w);
  PlantCore a(P(), o), b(P(), with);
  const Vec6 hover = hover_inputs(P(), false);
  const Vec8 dqd = (b.step(hover).qd_true - a.step(hover).qd_true) / o.dt;
  const Vec8 tau0 = input_matrix(P(), q) * clip_to_limits(P(), hover);
  const Vec8 ext = wrench_generalized_force(q, w.force_world, w.torque_body);
  const Vec8 expected = forward_dynamics_tau(P(), q, Vec8::Zero(), tau0 + ext, false) -
                        forward_dynamics_tau(P(), q, Vec8::Zero(), tau0, false);
  EXPECT_LT((dqd - expected).norm(), 1e-3 * expected.norm());
  EXPECT_GT(expected.norm(), 0.1);  // a real push
  EXPECT_NEAR((b.last().tau_ext - ext).norm(), 0.0, 1e-3 * ext.norm());
}

TEST(UnmodelledDynamics, BadOptionsAreRefused) {
  PlantOptions o = quiet();
  o.lag.rotor_up_s = -0.01;
  EXPECT_THROW(PlantCore(P(), o), std::invalid_argument);
  o = quiet();
  o.command_delay_steps = -1;
  EXPECT_THROW(PlantCore(P(), o), std::invalid_argument);
  o = quiet();
  ExternalWrench w;
  w.force_world[0] = std::numeric_limits<double>::quiet_NaN();
  o.wrenches.push_back(w);
  EXPECT_THROW(PlantCore(P(), o), std::invalid_argument);
}
