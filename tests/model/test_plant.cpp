#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amsys/model/plant.hpp"
#include "model_test_util.hpp"

using namespace amsys::model;
using amsys::model::testing::random_qd;

namespace {

const VehicleParams& P() {
  return default_vehicle_params();
}

PlantOptions quiet(double dt = 1e-3) {
  PlantOptions o;
  o.noise = false;
  o.dt = dt;
  return o;
}

// Tumbling, arm swinging initial state well away from hover.
void tumbling_state(Vec8& q, Vec8& qd) {
  q << 0.2, -0.1, 5.0, 0.3, 0.2, -0.25, 0.5, -0.7;
  qd << 0.4, -0.3, 1.0, 1.5, -1.0, 2.0, 3.0, -4.0;
}

}  // namespace

TEST(Plant, EnergyIsConservedInFreeFallWithTumblingAndArmSwing) {
  for (const bool payload : {false, true}) {
    PlantOptions o = quiet(5e-4);
    tumbling_state(o.q0, o.qd0);
    o.payload_attached = payload;
    PlantCore plant(P(), o);
    const double e0 = energy(P(), o.q0, o.qd0, payload);
    const double ke0 = kinetic_energy(P(), o.q0, o.qd0, payload);
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {  // 1 s
      const PlantSample& s = plant.step(Vec6::Zero());
      worst = std::max(worst, std::abs(energy(P(), s.q_true, s.qd_true, payload) - e0));
    }
    EXPECT_LT(worst / std::abs(e0), 1e-9);
    EXPECT_LT(worst / ke0, 1e-9);
    // It really tumbled and swung: yaw and joint 1 moved by more than 0.4 rad.
    EXPECT_GT(std::abs(plant.last().q_true[kTheta1] - o.q0[kTheta1]), 0.4);
    EXPECT_GT(std::abs(plant.last().q_true[kPsi] - o.q0[kPsi]), 0.4);
  }
}

TEST(Plant, EnergyGainEqualsWorkOfTheInputs) {
  PlantOptions o = quiet(5e-4);
  tumbling_state(o.q0, o.qd0);
  PlantCore plant(P(), o);
  Vec6 u;
  u << 3.0, 2.5, 3.2, 2.8, 0.2, -0.1;
  double work = 0.0;
  Vec8 q = o.q0, qd = o.qd0;
  double prev_power = qd.dot(input_matrix(P(), q) * u);
  for (int k = 0; k < 2000; ++k) {
    const PlantSample& s = plant.step(u);
    const double power = s.qd_true.dot(s.tau);
    work += 0.5 * (prev_power + power) * o.dt;  // trapezoid
    prev_power = power;
  }
  const PlantSample& s = plant.last();
  const double gain = energy(P(), s.q_true, s.qd_true, false) - energy(P(), o.q0, o.qd0, false);
  EXPECT_GT(std::abs(work), 1.0);
  EXPECT_NEAR(gain, work, 1e-5 * std::abs(work));
}

TEST(Plant, MomentumIsConservedWithoutGravityUnderJointTorques) {
  VehicleParams p = P();
  p.g = 0.0;
  finalize_vehicle_params(p);
  PlantOptions o = quiet(5e-4);
  tumbling_state(o.q0, o.qd0);
  o.payload_attached = true;
  PlantCore plant(p, o);
  const Vec3 l0 = linear_momentum(p, o.q0, o.qd0, true);
  const Vec3 h0 = angular_momentum(p, o.q0, o.qd0, true);
  double worst_l = 0.0, worst_h = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * o.dt;
    Vec6 u = Vec6::Zero();
    u[4] = 0.5 * std::sin(7.0 * t);
    u[5] = -0.3 * std::cos(5.0 * t);
    const PlantSample& s = plant.step(u);
    worst_l = std::max(worst_l, (linear_momentum(p, s.q_true, s.qd_true, true) - l0).norm());
    worst_h = std::max(worst_h, (angular_momentum(p, s.q_true, s.qd_true, true) - h0).norm());
  }
  EXPECT_GT(l0.norm(), 0.5);
  EXPECT_GT(h0.norm(), 0.05);
  // RK4 conserves energy far better than momentum (momentum is not a quadratic invariant of the
  // state in these coordinates): observed about 4e-9 and 1.3e-8 at dt = 0.5 ms.
  EXPECT_LT(worst_l / l0.norm(), 1e-7);
  EXPECT_LT(worst_h / h0.norm(), 1e-7);
  // The joints really moved under the torques.
  EXPECT_GT((plant.last().q_true.tail<2>() - o.q0.tail<2>()).norm(), 1.0);
}

TEST(Plant, FreeFallAcceleratesCentreOfMassAtMinusG) {
  PlantOptions o = quiet();
  tumbling_state(o.q0, o.qd0);
  PlantCore plant(P(), o);
  const Vec3 l0 = linear_momentum(P(), o.q0, o.qd0, false);
  for (int k = 0; k < 500; ++k) plant.step(Vec6::Zero());
  const PlantSample& s = plant.last();
  const Vec3 expected = l0 + Vec3(0, 0, -total_mass(P(), false) * P().g * 0.5);
  EXPECT_LT((linear_momentum(P(), s.q_true, s.qd_true, false) - expected).norm(), 1e-9);
}

TEST(Plant, HoverInputsHoldTheVehicleStill) {
  for (const bool payload : {false, true}) {
    PlantOptions o = quiet();
    o.payload_attached = payload;
    PlantCore plant(P(), o);
    for (int k = 0; k < 2000; ++k) plant.step(hover_inputs(P(), payload));
    EXPECT_LT((plant.last().q_true - o.q0).norm(), 1e-9);
    EXPECT_LT(plant.last().qd_true.norm(), 1e-9);
  }
}

TEST(Plant, PayloadAttachAndReleaseKeepStateContinuousAndChangeHoverThrust) {
  const VehicleParams& p = P();
  const Vec6 delta = hover_inputs(p, true) - hover_inputs(p, false);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(delta[j], 0.150 * p.g / 4.0, 1e-12);
  EXPECT_NEAR(delta[4], 0.0, 1e-12);

  PlantCore plant(p, quiet());
  plant.schedule_payload_attach(0.5, p.payload_mass);
  plant.schedule_payload_release(1.5);
  Vec8 prev_q = plant.last().q_true, prev_qd = plant.last().qd_true;
  double max_dq = 0.0, max_dqd = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const std::int64_t t_ns = plant.time_ns();
    const bool held = t_ns >= 500'000'000 && t_ns < 1'500'000'000;
    // The controller's hover thrust follows the payload: 0.150 g / 4 more per rotor while held.
    const PlantSample& s = plant.step(hover_inputs(p, held));
    EXPECT_EQ(s.payload_attached, held) << "t = " << s.t;
    max_dq = std::max(max_dq, (s.q_true - prev_q).norm());
    max_dqd = std::max(max_dqd, (s.qd_true - prev_qd).norm());
    prev_q = s.q_true;
    prev_qd = s.qd_true;
  }
  // With matching thrust the vehicle never moves, so neither event made q or q' jump.
  EXPECT_LT((plant.last().q_true - PlantOptions{}.q0).norm(), 1e-9);
  EXPECT_LT(max_dq, 1e-9);
  EXPECT_LT(max_dqd, 1e-9);

  // Without the extra thrust the payload pulls the vehicle down at m_p g / m_tot, smoothly.
  PlantCore sinking(p, quiet());
  sinking.step(hover_inputs(p, false));
  const Vec8 qd_before = sinking.last().qd_true;
  sinking.attach_payload();
  const PlantSample& s = sinking.step(hover_inputs(p, false));
  EXPECT_NEAR(s.qd_true[kZ] - qd_before[kZ], -0.150 * p.g / 1.35 * 1e-3, 1e-9);
  EXPECT_TRUE(s.payload_attached);
  sinking.release_payload();
  EXPECT_FALSE(sinking.payload_attached());
}

TEST(Plant, CommandsAreClippedToPhysicalLimitsAndEveryClipIsCounted) {
  PlantCore plant(P(), quiet());
  Vec6 u;
  u << 10.0, -1.0, 4.0, 4.0, 1.0, -0.5;
  for (int k = 0; k < 3; ++k) plant.step(u);
  const PlantSample& s = plant.last();
  EXPECT_EQ(s.u_commanded, u);
  EXPECT_EQ(s.u_clipped, (Vec6() << 8.0, 0.0, 4.0, 4.0, 0.7, -0.4).finished());
  const std::array<std::uint64_t, 6> expected{3, 3, 0, 0, 3, 3};
  EXPECT_EQ(s.clip_counts, expected);
  plant.step(hover_inputs(P(), false));
  EXPECT_EQ(plant.last().clip_counts, expected);
}

TEST(Plant, NonFiniteCommandIsRefusedAndTheLastValidOneHeld) {
  PlantCore plant(P(), quiet());
  Vec6 u = hover_inputs(P(), false);
  u[0] += 0.1;
  plant.step(u);
  Vec6 bad = u;
  bad[3] = std::nan("");
  const PlantSample& s = plant.step(bad);
  EXPECT_EQ(s.rejected_commands, 1u);
  EXPECT_EQ(s.u_clipped, u);
  EXPECT_TRUE(s.q_true.allFinite());
}

TEST(Plant, FaultsActOnTheRealActuatorOnly) {
  PlantCore plant(P(), quiet());
  FaultSpec f;
  f.actuator = Actuator::rotor1;
  f.loss = 0.3;
  f.start_s = 0.1;
  plant.inject_fault(f);
  const Vec6 u = hover_inputs(P(), false);
  for (int k = 0; k < 99; ++k) plant.step(u);
  EXPECT_TRUE(plant.last().gains.nominal());
  plant.step(u);
  // At t = 0.1 s the fault is in effect from now on; the motion up to now was nominal.
  EXPECT_DOUBLE_EQ(plant.last().gains.thrust_efficiency[0], 0.7);
  EXPECT_LT((plant.last().q_true - PlantOptions{}.q0).norm(), 1e-9);
  plant.step(u);
  const PlantSample& s = plant.last();
  EXPECT_DOUBLE_EQ(s.gains.thrust_efficiency[0], 0.7);
  EXPECT_NEAR(s.u_effective[0], 0.7 * u[0], 1e-15);
  EXPECT_EQ(s.u_effective.tail<5>(), u.tail<5>());
  EXPECT_LT((s.tau - input_matrix(P(), s.q_true, s.gains) * u).norm(), 1e-15);
  // The model a controller uses is untouched: nominal B differs from what the plant applies.
  EXPECT_GT((input_matrix(P(), s.q_true) * u - s.tau).norm(), 0.5);
  for (int k = 0; k < 100; ++k) plant.step(u);
  EXPECT_GT(plant.last().q_true[kTheta], 1e-3);  // pitches nose up as N predicts
  plant.clear_fault(Actuator::rotor1);
  EXPECT_TRUE(plant.gains_now().nominal());
}

TEST(FaultSchedule, AbruptRampedTimedSeveralAndClearable) {
  FaultSchedule faults;
  EXPECT_TRUE(faults.gains_at(100.0).nominal());

  FaultSpec ramp{Actuator::rotor2, 0.4, 1.0, 1.0, 0.5, 3.0};
  faults.inject(ramp);
  EXPECT_DOUBLE_EQ(faults.gains_at(0.99).thrust_efficiency[1], 1.0);
  EXPECT_NEAR(faults.gains_at(1.25).thrust_efficiency[1], 0.8, 1e-12);
  EXPECT_NEAR(faults.gains_at(2.0).thrust_efficiency[1], 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(faults.gains_at(4.0).thrust_efficiency[1], 1.0);  // duration over

  FaultSpec servo{Actuator::joint2, 0.5, 1.0, 1.5, 0.0, 0.0};
  FaultSpec drag{Actuator::rotor4, 0.1, 1.5, 1.5, 0.0, 0.0};
  faults.inject(servo);
  faults.inject(drag);
  const ActuatorGains g = faults.gains_at(2.0);
  EXPECT_NEAR(g.thrust_efficiency[1], 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(g.torque_efficiency[1], 0.5);
  EXPECT_DOUBLE_EQ(g.thrust_efficiency[3], 0.9);
  EXPECT_DOUBLE_EQ(g.drag_ratio_gain[3], 1.5);
  EXPECT_DOUBLE_EQ(g.thrust_efficiency[0], 1.0);
  EXPECT_DOUBLE_EQ(g.torque_efficiency[0], 1.0);

  // A new fault on the same actuator replaces the old and ramps from where the old one was.
  faults.inject(FaultSpec{Actuator::rotor2, 0.2, 1.0, 2.0, 1.0, 0.0});
  EXPECT_NEAR(faults.gains_at(1.9).thrust_efficiency[1], 0.6, 1e-12);
  EXPECT_NEAR(faults.gains_at(2.5).thrust_efficiency[1], 0.7, 1e-12);
  EXPECT_NEAR(faults.gains_at(10.0).thrust_efficiency[1], 0.8, 1e-12);

  faults.clear(Actuator::joint2);
  EXPECT_DOUBLE_EQ(faults.gains_at(2.0).torque_efficiency[1], 1.0);
  EXPECT_FALSE(faults.has_fault(Actuator::joint2));
  EXPECT_TRUE(faults.has_fault(Actuator::rotor4));
  faults.clear_all();
  EXPECT_TRUE(faults.gains_at(2.0).nominal());

  EXPECT_THROW(faults.inject(FaultSpec{Actuator::rotor1, 1.5}), std::invalid_argument);
  EXPECT_THROW(faults.inject(FaultSpec{Actuator::joint1, 0.1, 2.0}), std::invalid_argument);
  EXPECT_THROW(faults.inject(FaultSpec{Actuator::rotor1, 0.1, 1.0, 0.0, -1.0}),
               std::invalid_argument);
}

TEST(Actuators, NamesParseAndFormat) {
  for (int i = 0; i < kActuatorCount; ++i) {
    const Actuator a = static_cast<Actuator>(i);
    EXPECT_EQ(parse_actuator(actuator_name(a)), a);
  }
  EXPECT_EQ(actuator_name(Actuator::joint2), "joint2");
  EXPECT_EQ(parse_actuator("rotor3"), Actuator::rotor3);
  EXPECT_FALSE(parse_actuator("rotor5").has_value());
}

TEST(SensorNoise, HasThePapersMeanAndStandardDeviationPerComponent) {
  SensorNoise noise(P().noise_mean, P().noise_std, 7);
  const int n = 100000;
  Vec8 sum = Vec8::Zero(), sum_sq = Vec8::Zero();
  for (int k = 0; k < n; ++k) {
    const Vec8 e = noise.sample();
    sum += e;
    sum_sq += e.cwiseProduct(e);
  }
  const Vec8 mean = sum / n;
  const Vec8 std_dev = (sum_sq / n - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(mean[i], 1e-3, 1e-4) << i;  // 6 standard errors
    EXPECT_NEAR(std_dev[i], 5e-3, 0.02 * 5e-3) << i;
  }
}

TEST(Plant, MeasurementNoiseIsSeededReproducibleAndKeptApartFromTruth) {
  PlantOptions o;
  o.seed = 42;
  PlantCore a(P(), o), b(P(), o);
  o.seed = 43;
  PlantCore c(P(), o);
  PlantCore clean(P(), quiet());
  SensorNoise reference(P().noise_mean, P().noise_std, 42);
  ASSERT_EQ(a.last().q_measured, a.last().q_true + reference.sample());  // initial measurement
  const Vec6 u = hover_inputs(P(), false);
  for (int k = 0; k < 1000; ++k) {
    const PlantSample& sa = a.step(u);
    const PlantSample& sb = b.step(u);
    const PlantSample& sc = c.step(u);
    const PlantSample& s0 = clean.step(u);
    ASSERT_EQ(sa.q_measured, sb.q_measured);
    ASSERT_NE(sa.q_measured, sc.q_measured);
    ASSERT_EQ(sa.q_true, s0.q_true);  // noise never reaches the truth
    ASSERT_EQ(s0.q_measured, s0.q_true);
    ASSERT_EQ(sa.q_measured, sa.q_true + reference.sample());
  }
  // The same seed after reset gives the same sequence again.
  a.reset(PlantOptions{}.q0);
  PlantCore fresh(P(), [] {
    PlantOptions f;
    f.seed = 42;
    return f;
  }());
  EXPECT_EQ(a.last().q_measured, fresh.last().q_measured);
  EXPECT_EQ(a.step(u).q_measured, fresh.step(u).q_measured);
}

TEST(Plant, RungeKuttaConvergesAtFourthOrderWithSubsteps) {
  Vec8 q0, qd0;
  tumbling_state(q0, qd0);
  Vec6 u;
  u << 3.0, 2.5, 3.2, 2.8, 0.2, -0.1;
  auto run = [&](int substeps) {
    PlantOptions o = quiet(4e-3);
    o.substeps = substeps;
    o.q0 = q0;
    o.qd0 = qd0;
    PlantCore plant(P(), o);
    for (int k = 0; k < 50; ++k) plant.step(u);
    EXPECT_NEAR(plant.time(), 0.2, 1e-12);
    return plant.last().q_true;
  };
  const Vec8 ref = run(32);
  const double e1 = (run(1) - ref).norm(), e2 = (run(2) - ref).norm();
  EXPECT_GT(e1 / e2, 12.0);  // 16 for a fourth-order method
  EXPECT_LT(e1 / e2, 20.0);
}

TEST(Plant, TimeAndSequenceAdvancePerStep) {
  PlantCore plant(P(), quiet());
  EXPECT_EQ(plant.last().seq, 0u);
  EXPECT_EQ(plant.last().stamp_ns, 0);
  for (int k = 0; k < 1500; ++k) plant.step(hover_inputs(P(), false));
  EXPECT_EQ(plant.last().seq, 1500u);
  EXPECT_EQ(plant.last().stamp_ns, 1'500'000'000);
  EXPECT_DOUBLE_EQ(plant.time(), 1.5);
  plant.step(hover_inputs(P(), false), 2.5e-4);
  EXPECT_EQ(plant.time_ns(), 1'500'250'000);
  EXPECT_THROW(plant.step(Vec6::Zero(), 0.0), std::invalid_argument);
}
