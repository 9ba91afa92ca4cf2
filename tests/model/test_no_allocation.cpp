// Counts heap allocations made while stepping the plant and evaluating the dynamics: the 1 kHz
// loop must not allocate (docs/architecture.md, "Conventions").
#include <gtest/gtest.h>

#include "amsys/model/plant.hpp"

#include "../util/counting_allocator.hpp"

using amsys::test::g_allocations;
using amsys::test::g_counting;

using namespace amsys::model;

TEST(NoAllocation, PlantStepAndDynamicsEvaluationDoNotAllocate) {
  PlantOptions o;
  o.substeps = 2;
  PlantCore plant(default_vehicle_params(), o);
  FaultSpec f;
  f.actuator = Actuator::rotor3;
  f.loss = 0.25;
  f.start_s = 0.05;
  f.ramp_s = 0.02;
  plant.inject_fault(f);
  plant.schedule_payload_attach(0.03, 0.15);
  Vec6 u = hover_inputs(default_vehicle_params(), false);
  u[0] = 9.0;  // exercise the clip counter too
  DynamicsTerms terms;
  Vec8 qd = Vec8::Constant(0.3);

  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) plant.step(u);
  evaluate_dynamics(default_vehicle_params(), plant.last().q_true, qd, true, plant.gains_now(),
                    terms);
  const Vec8 qdd = forward_dynamics(default_vehicle_params(), plant.last().q_true, qd, u, true);
  g_counting = false;

  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(qdd.allFinite());
  EXPECT_TRUE(plant.last().payload_attached);
  EXPECT_LT(plant.last().gains.thrust_efficiency[2], 1.0);
}

TEST(NoAllocation, PlantStepWithLagDelaysAndWrenchesDoesNotAllocate) {
  PlantOptions o;
  o.lag = {0.025, 0.05, 0.02};
  o.sensor_delay_steps = 3;
  o.command_delay_steps = 2;
  o.thrust_scale = {0.92, 1.0, 1.0, 1.0};
  ExternalWrench w;
  w.start_s = 0.01;
  w.rise_s = 0.02;
  w.force_world = Vec3(1.0, 0.0, 0.0);
  w.torque_body = Vec3(0.0, 0.0, 0.01);
  o.wrenches = {w, w};
  PlantCore plant(default_vehicle_params(), o);
  const Vec6 u = hover_inputs(default_vehicle_params(), false);
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) plant.step(u);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(plant.last().tau_ext.norm(), 0.0);
}

TEST(NoAllocation, CounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<double>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 1);
}
