// runtime::EstimatorNode (issue 5 item 2): the estimator service must reproduce the controller's
// built-in estimator bit for bit, and a controller fed its estimate must command bit for bit what
// the controller with the built-in estimator commands. This is what makes the distributed lockstep
// run equal amsys-sim.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "amsys/model/dynamics.hpp"
#include "amsys/model/plant.hpp"
#include "amsys/planning/planner.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/estimator_node.hpp"
#include "amsys/sim/runner.hpp"
#include "core_loop.hpp"

using namespace amsys;

namespace {

// Bitwise equality (== on doubles would call -0.0 and 0.0 equal and NaN unequal).
template <typename A, typename B>
bool same_bits(const A& a, const B& b) {
  static_assert(sizeof(typename A::Scalar) == sizeof(typename B::Scalar));
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(typename A::Scalar) * a.size()) == 0;
}

}  // namespace

// The closed loop of amsys-sim (hover.yaml: the paper's move) with a payload and a rotor fault on
// the plant, run three ways in parallel on the same measurements: controller A with its built-in
// estimator drives the plant; the EstimatorNode gets every measurement and A's commands;
// controller B steps on the node's estimate. Every step: node == A's estimate, B's command == A's.
struct LoopCase {
  std::string profile;
  bool noise;  // paper-stable is not meant to run with the paper's noise (docs/control.md §5)
};

class EstimatorNodeLockstep : public ::testing::TestWithParam<LoopCase> {};

TEST_P(EstimatorNodeLockstep, ReproducesTheBuiltInEstimatorBitForBit) {
  const LoopCase& c = GetParam();
  const model::VehicleParams vehicle = model::default_vehicle_params();
  const control::ControllerProfile profile =
      control::load_controller_profile(test::kRoot + "/deploy/config/controller.yaml", c.profile);
  const planning::Scenario sc =
      planning::load_scenario(test::kRoot + "/deploy/scenarios/hover.yaml");
  planning::Planner planner(runtime::arm_geometry(vehicle), 0.0, sc.initial_zeta);
  for (const planning::TaskGoal& g : sc.goals) planner.plan(g);

  model::PlantOptions po;
  po.noise = c.noise;
  po.noise_mean = model::Vec8::Constant(sc.noise.mean);
  po.noise_std = model::Vec8::Constant(sc.noise.stddev);
  po.seed = 7;
  model::PlantCore plant(vehicle, po);
  plant.schedule_payload_attach(4.0, 0.15);
  model::FaultSpec f;
  f.actuator = model::Actuator::rotor2;
  f.loss = 0.25;
  f.start_s = 6.0;
  plant.inject_fault(f);

  control::Controller a(profile, vehicle);
  control::Controller b(a.shared_design());
  runtime::EstimatorNode node(a.shared_design());
  EXPECT_FALSE(node.started());
  EXPECT_TRUE(node.ready_for(0));

  const int steps = 12000;  // 12 s: the move (3-9 s), the payload and the fault
  int estimate_mismatch = -1, command_mismatch = -1;
  for (int k = 0; k < steps; ++k) {
    const model::PlantSample& y = plant.last();
    ASSERT_TRUE(node.ready_for(y.seq)) << "step " << k;
    const control::ControllerInput in =
        control::make_input(y.t, y.seq, y.q_measured, planner.sample(y.t));
    const control::ControllerOutput& out_a = a.step(in);
    const estimation::StateEstimate& est = node.on_measurement(y.seq, y.q_measured);
    EXPECT_EQ(node.last_seq(), y.seq);
    if (estimate_mismatch < 0 &&
        !(same_bits(est.q, out_a.q_hat) && same_bits(est.qd, out_a.qd_hat))) {
      estimate_mismatch = k;
    }
    const control::ControllerOutput& out_b = b.step(in, est);
    if (command_mismatch < 0 &&
        !(same_bits(out_b.u, out_a.u) && same_bits(out_b.tau_dis_hat, out_a.tau_dis_hat))) {
      command_mismatch = k;
    }
    // The estimator service hears the command the plant applies (A's; equal to B's).
    node.on_command(y.seq, out_a.u);
    EXPECT_FALSE(node.ready_for(y.seq + 2));
    plant.step(out_a.u);
  }
  std::printf(
      "[ estimator ] profile %s, noise %d: %d steps, first estimate mismatch %d, first "
      "command mismatch %d (-1: none); final z %.4f m\n",
      c.profile.c_str(), c.noise, steps, estimate_mismatch, command_mismatch,
      plant.last().q_true[model::kZ]);
  EXPECT_EQ(estimate_mismatch, -1);
  EXPECT_EQ(command_mismatch, -1);
  // A run that went nowhere would prove little: the loop held the goal.
  EXPECT_NEAR(plant.last().q_true[model::kZ], 1.2, 0.05);
}

// tuned: Kalman filter on [q, qd, d]; paper-stable: the paper's pseudo-derivative filter.
INSTANTIATE_TEST_SUITE_P(Profile, EstimatorNodeLockstep,
                         ::testing::Values(LoopCase{"tuned", true}, LoopCase{"tuned", false},
                                           LoopCase{"paper-stable", false}),
                         [](const auto& info) {
                           std::string n = info.param.profile + (info.param.noise ? "_noise" : "");
                           for (char& ch : n) {
                             if (ch == '-') ch = '_';
                           }
                           return n;
                         });

// A command that arrives after the next measurement (realtime) produces its force with the
// estimate of the measurement it answers, not the latest one.
TEST(EstimatorNode, CommandForceUsesTheEstimateOfTheMeasurementItAnswers) {
  const model::VehicleParams vehicle = model::default_vehicle_params();
  auto design = std::make_shared<const control::ControllerDesign>(test::tuned_profile(), vehicle);
  runtime::EstimatorNode node(design);
  estimation::Estimator ref(design->estimator_config());

  model::PlantOptions po;
  po.seed = 3;
  model::PlantCore plant(vehicle, po);
  const control::StartState s0 = control::start_state(
      *design, plant.last().q_measured - design->profile().estimator.measurement_bias);
  ref.reset(s0.q0, s0.tau);
  model::Vec8 tau_ref = s0.tau;

  model::Vec6 u = model::hover_inputs(vehicle, false);
  model::Vec8 q_hat_of[8];
  std::uint64_t seq = 0;
  auto measure = [&] {
    const model::PlantSample& y = plant.last();
    seq = y.seq;
    const estimation::StateEstimate& e = node.on_measurement(y.seq, y.q_measured);
    const estimation::StateEstimate& r = ref.update(y.q_measured, tau_ref);
    EXPECT_TRUE(same_bits(e.q, r.q)) << "seq " << y.seq;
    EXPECT_TRUE(same_bits(e.qd, r.qd)) << "seq " << y.seq;
    q_hat_of[y.seq] = r.q;
  };
  // In order: m0, c0, m1, c1.
  measure();
  node.on_command(0, u);
  tau_ref = model::input_matrix(vehicle, q_hat_of[0]) * u;
  plant.step(u);
  measure();
  EXPECT_FALSE(node.ready_for(3));
  node.on_command(1, u);
  tau_ref = model::input_matrix(vehicle, q_hat_of[1]) * u;
  plant.step(u);
  // m2 and m3 before c2 arrives: m3's update still uses c1's force; then c2 with m2's estimate.
  measure();
  plant.step(u);
  EXPECT_FALSE(node.ready_for(3));
  measure();
  model::Vec6 u2 = u;
  u2[0] += 0.5;
  u2[5] = 0.1;
  node.on_command(2, u2);
  EXPECT_TRUE(node.ready_for(3));
  tau_ref = model::input_matrix(vehicle, q_hat_of[2]) * u2;
  plant.step(u2);
  measure();
  ASSERT_EQ(seq, 4u);
}
