// runtime::PlantNode without DDS (docs/architecture.md, "Failsafe"):
// failsafe on missed command deadlines in a closed loop with the real controller at 1 kHz, the
// return from failsafe without a jump, refused commands, and scheduled fault / payload events.
//
// The clock: the plant steps at wall time k * dt (= its plant time); the controller answers
// measurement k `latency` later; the node then steps at (k + 1) * dt. Silence is simulated by not
// calling on_command.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "amsys/model/dynamics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/runtime/service_options.hpp"
#include "core_loop.hpp"

using namespace amsys;
using FailsafeMode = msg::FailsafeState;
using runtime::PlantNode;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

msg::PayloadEvent payload(std::uint32_t id, bool attach, double mass_kg, std::int64_t at_ns) {
  msg::PayloadEvent p{};
  p.command_id = id;
  p.action =
      static_cast<std::uint8_t>(attach ? msg::PayloadAction::attach : msg::PayloadAction::release);
  p.mass_kg = mass_kg;
  p.at_ns = at_ns;
  return p;
}

model::PlantOptions plant_options(std::uint64_t seed = 1) {
  model::PlantOptions p;
  p.noise = true;  // the vehicle file's noise: the paper's N(1e-3, 5e-3^2)
  p.seed = seed;
  return p;
}

struct ClosedLoop {
  model::VehicleParams vehicle = model::default_vehicle_params();
  control::ControllerProfile profile = test::tuned_profile();
  runtime::FailsafeOptions failsafe;
  PlantNode node;
  std::unique_ptr<control::Controller> controller;
  double dt = profile.period_s;
  double latency_s = 0.3e-3;  // measurement -> command arrival
  double last_command_s = -1.0;
  model::Vec6 last_u = model::Vec6::Zero();  // the controller's last command
  model::Vec6 zeta_ref = test::hover_zeta();

  explicit ClosedLoop(const runtime::FailsafeOptions& fo = {}, std::uint64_t seed = 1)
      : failsafe(fo),
        node(vehicle, plant_options(seed), fo),
        controller(std::make_unique<control::Controller>(profile, vehicle)) {}

  double now() const { return node.plant().time(); }

  // The controller steps on the latest measurement. `deliver`: its command reaches the plant.
  void step(bool deliver = true) {
    const model::PlantSample& y = node.last();
    const double t = y.t;
    const control::ControllerOutput& out =
        controller->step(test::hover_input(t, y.seq, y.q_measured, zeta_ref));
    last_u = out.u;
    if (deliver) {
      EXPECT_TRUE(node.on_command(out.u, t + latency_s));
      last_command_s = t + latency_s;
    }
    node.step(t + dt, true);
  }
  // Silence: nobody computes or sends a command.
  void silent_step() { node.step(now() + dt, true); }
};

bool within_limits(const model::VehicleParams& v, const model::Vec6& u) {
  for (int j = 0; j < 6; ++j) {
    if (!(u[j] >= v.u_min[j] && u[j] <= v.u_max[j])) return false;
  }
  return true;
}

// What the vehicle did during `duration_s` of safe descent (silence from the controller); the
// vertical-speed figures from `settle_s` on.
struct DescentStats {
  double max_tilt = 0.0, max_joint_dev = 0.0, max_yaw_rate = 0.0;
  double vz_settled = 0.0, vz_min = 0.0, vz_max = -1e9;
  bool limits_ok = true;
  bool stayed_in_descent = true;
};

DescentStats watch_descent(ClosedLoop& loop, double settle_s, double duration_s) {
  DescentStats d;
  const double t0 = loop.now();
  const model::Vec8 q_hold = loop.node.failsafe_state().q_hold;
  bool settled = false;
  while (loop.now() < t0 + duration_s) {
    loop.silent_step();
    const model::PlantSample& y = loop.node.last();
    d.stayed_in_descent =
        d.stayed_in_descent && loop.node.failsafe_mode() == FailsafeMode::safe_descent;
    d.max_tilt =
        std::max({d.max_tilt, std::abs(y.q_true[model::kTheta]), std::abs(y.q_true[model::kPhi])});
    for (int i : {model::kTheta1, model::kTheta2}) {
      d.max_joint_dev = std::max(d.max_joint_dev, std::abs(y.q_true[i] - q_hold[i]));
    }
    d.max_yaw_rate = std::max(d.max_yaw_rate, std::abs(y.qd_true[model::kPsi]));
    d.limits_ok = d.limits_ok && within_limits(loop.vehicle, loop.node.applied_command());
    if (loop.now() >= t0 + settle_s) {
      if (!settled) d.vz_settled = y.qd_true[model::kZ];
      settled = true;
      d.vz_min = std::min(d.vz_min, y.qd_true[model::kZ]);
      d.vz_max = std::max(d.vz_max, y.qd_true[model::kZ]);
    }
  }
  return d;
}

}  // namespace

// Holding within 3-4 control periods of the last command (issue: failsafe within 5), holding
// applies exactly the last valid command, safe descent after the grace.
class FailsafeTiming : public ::testing::TestWithParam<double> {};

TEST_P(FailsafeTiming, HoldsWithinFourPeriodsThenDescendsAfterTheGrace) {
  ClosedLoop loop;
  loop.latency_s = GetParam();
  for (int k = 0; k < 1000; ++k) loop.step();
  ASSERT_EQ(loop.node.failsafe_mode(), FailsafeMode::normal);
  EXPECT_EQ(loop.node.missed_deadlines(), 0u);
  const model::Vec6 last_valid = loop.last_u;
  const double t_last = loop.last_command_s;

  double hold_at = -1.0, descent_at = -1.0;
  for (int k = 0; k < 40; ++k) {
    loop.silent_step();
    const double now = loop.now();
    if (loop.node.failsafe_mode() == FailsafeMode::holding && hold_at < 0) hold_at = now;
    if (loop.node.failsafe_mode() == FailsafeMode::safe_descent && descent_at < 0) {
      descent_at = now;
    }
    if (loop.node.failsafe_mode() != FailsafeMode::safe_descent) {
      // Normal (before the deadline) and holding: the last valid command, unchanged.
      EXPECT_EQ(loop.node.applied_command(), last_valid) << "at " << now - t_last << " s";
    }
  }
  ASSERT_GT(hold_at, 0.0);
  ASSERT_GT(descent_at, 0.0);
  const double hold_periods = (hold_at - t_last) / loop.dt;
  const double descent_periods = (descent_at - t_last) / loop.dt;
  std::printf(
      "[ failsafe ] latency %.1f ms: holding %.2f periods, safe descent %.2f periods "
      "after the last command\n",
      loop.latency_s * 1e3, hold_periods, descent_periods);
  EXPECT_GT(hold_periods, 3.0 - 1e-9);
  EXPECT_LE(hold_periods, 4.0 + 1e-9);
  EXPECT_LE(hold_periods, 5.0);  // the bound
  const double grace_periods = loop.failsafe.grace_s / loop.dt;
  EXPECT_GT(descent_periods, 3.0 + grace_periods - 1e-9);
  EXPECT_LE(descent_periods, 4.0 + grace_periods + 1e-9);
  EXPECT_EQ(loop.node.missed_deadlines(), 1u);
  EXPECT_EQ(loop.node.failsafe_entries(), 1u);
}

INSTANTIATE_TEST_SUITE_P(Latency, FailsafeTiming, ::testing::Values(0.1e-3, 0.5e-3, 0.9e-3));

// Five seconds of safe descent from hover: -0.3 m/s, level, joints held, inside the limits; then a
// restarted controller takes over without a jump and brings the vehicle back.
TEST(PlantNodeFailsafe, DescendsSlowlyAndLevelThenResumesWithoutAJump) {
  ClosedLoop loop;
  for (int k = 0; k < 2000; ++k) loop.step();
  const model::Vec8 q_start = loop.node.last().q_true;
  // Silence until safe descent begins.
  while (loop.node.failsafe_mode() != FailsafeMode::safe_descent) loop.silent_step();
  const DescentStats d = watch_descent(loop, 1.0, 5.0);
  EXPECT_TRUE(d.stayed_in_descent);
  const model::PlantSample& end = loop.node.last();
  std::printf(
      "[ failsafe ] descent: vz after 1 s %.3f m/s, in [%.3f, %.3f] over 1-5 s, "
      "max |tilt| %.4f rad, max joint drift %.4f rad, max |yaw rate| %.4f rad/s, "
      "z %.3f -> %.3f m, x/y drift %.3f/%.3f m\n",
      d.vz_settled, d.vz_min, d.vz_max, d.max_tilt, d.max_joint_dev, d.max_yaw_rate,
      q_start[model::kZ], end.q_true[model::kZ], end.q_true[model::kX] - q_start[model::kX],
      end.q_true[model::kY] - q_start[model::kY]);
  EXPECT_NEAR(d.vz_settled, -loop.failsafe.descent_rate_mps, 0.05);
  EXPECT_GT(d.vz_min, -loop.failsafe.descent_rate_mps - 0.05);
  EXPECT_LT(d.vz_max, -loop.failsafe.descent_rate_mps + 0.05);
  EXPECT_LT(d.max_tilt, 0.1);
  EXPECT_LT(d.max_joint_dev, 0.05);
  EXPECT_TRUE(d.limits_ok);
  EXPECT_NEAR(end.q_true[model::kZ] - q_start[model::kZ], -1.5, 0.15);

  // A restarted controller (the SIGKILL case): a fresh Controller resets at the measurement and
  // answers with the planner's hold (hover at z = 1 m).
  loop.controller = std::make_unique<control::Controller>(loop.profile, loop.vehicle);
  const model::Vec6 failsafe_u = loop.node.applied_command();
  const double tb = loop.failsafe.resume_blend_s;
  const model::Vec6 range = loop.vehicle.u_max - loop.vehicle.u_min;
  model::Vec6 prev_applied = failsafe_u;
  model::Vec6 prev_ctrl = model::Vec6::Zero();
  double max_excess = -1e9;
  double max_step_rotor = 0.0, max_step_joint = 0.0;
  const double t_resume = loop.now();
  for (int k = 0; k < 8000; ++k) {
    loop.step();
    ASSERT_EQ(loop.node.failsafe_mode(), FailsafeMode::normal) << "step " << k;
    const model::Vec6& a = loop.node.applied_command();
    ASSERT_TRUE(within_limits(loop.vehicle, a)) << "step " << k << ": " << a.transpose();
    if (k == 0) {
      // The first step after the return applies what the failsafe applied last: no jump at all.
      EXPECT_LT((a - failsafe_u).cwiseAbs().maxCoeff(), 1e-12);
    } else {
      const model::Vec6 da = (a - prev_applied).cwiseAbs();
      const model::Vec6 dc = (loop.last_u - prev_ctrl).cwiseAbs();
      // The blend moves at most dt / tb of the actuator range per period, plus what the
      // controller's own command moved.
      max_excess = std::max(max_excess, (da - dc - (loop.dt / tb) * range).maxCoeff());
      max_step_rotor = std::max(max_step_rotor, da.head<4>().maxCoeff());
      max_step_joint = std::max(max_step_joint, da.tail<2>().maxCoeff());
    }
    if (loop.now() - t_resume > tb + 2 * loop.dt) {
      ASSERT_EQ(a, loop.last_u) << "blend over: the controller's command is applied as is";
    }
    prev_applied = a;
    prev_ctrl = loop.last_u;
  }
  const model::PlantSample& back = loop.node.last();
  std::printf(
      "[ failsafe ] resume: largest applied change per period %.4f N (rotors) %.4f N m "
      "(joints); after 8 s z %.3f m, |x|,|y| %.3f %.3f m\n",
      max_step_rotor, max_step_joint, back.q_true[model::kZ], back.q_true[model::kX],
      back.q_true[model::kY]);
  EXPECT_LE(max_excess, 1e-9);
  EXPECT_NEAR(back.q_true[model::kZ], 1.0, 0.05);
  EXPECT_LT(std::abs(back.q_true[model::kX]) + std::abs(back.q_true[model::kY]), 0.1);
  EXPECT_EQ(loop.node.failsafe_entries(), 1u);
}

// A short outage (a network spike past the grace) while the controller keeps running: it comes
// back within the blend, inside the limits, and the hover is barely disturbed.
TEST(PlantNodeFailsafe, ShortOutageWithTheControllerRunningRecoversInsideTheLimits) {
  ClosedLoop loop;
  for (int k = 0; k < 2000; ++k) loop.step();
  const model::Vec8 q0 = loop.node.last().q_true;
  for (int k = 0; k < 40; ++k) loop.step(false);  // computed but lost
  EXPECT_EQ(loop.node.failsafe_mode(), FailsafeMode::safe_descent);
  double max_dev = 0.0;
  for (int k = 0; k < 3000; ++k) {
    loop.step();
    ASSERT_EQ(loop.node.failsafe_mode(), FailsafeMode::normal);
    ASSERT_TRUE(within_limits(loop.vehicle, loop.node.applied_command())) << "step " << k;
    max_dev = std::max(max_dev, (loop.node.last().q_true - q0).head<3>().norm());
  }
  std::printf("[ failsafe ] 40 ms outage: max position deviation %.4f m\n", max_dev);
  EXPECT_LT(max_dev, 0.05);
  EXPECT_LT((loop.node.last().q_true - q0).head<3>().norm(), 0.02);
}

// Commands that stop between the deadline and the end of the grace are held, never blended.
TEST(PlantNodeFailsafe, CommandsBackDuringTheGraceResumeDirectly) {
  ClosedLoop loop;
  for (int k = 0; k < 500; ++k) loop.step();
  for (int k = 0; k < 10; ++k) loop.step(false);
  ASSERT_EQ(loop.node.failsafe_mode(), FailsafeMode::holding);
  loop.step();
  EXPECT_EQ(loop.node.failsafe_mode(), FailsafeMode::normal);
  EXPECT_EQ(loop.node.applied_command(), loop.last_u);
  EXPECT_EQ(loop.node.failsafe_entries(), 0u);
  EXPECT_EQ(loop.node.missed_deadlines(), 1u);
}

// Refused: NaN, Inf, outside [0, 8] N, +-0.7 and +-0.4 N m; counted; the last valid one stands.
TEST(PlantNodeCommands, InvalidCommandsAreRefusedCountedAndTheLastValidStands) {
  const model::VehicleParams v = model::default_vehicle_params();
  PlantNode node(v, plant_options(), {});
  model::Vec6 good;
  good << 3.1, 3.2, 3.3, 3.4, 0.1, -0.1;
  ASSERT_TRUE(node.on_command(good, 0.0));
  node.step(1e-3, true);
  EXPECT_EQ(node.applied_command(), good);

  struct Bad {
    int j;
    double value;
  };
  const Bad bad[] = {{0, kNaN},   {1, kInf},    {2, -kInf},  {3, 8.0 + 1e-9}, {0, -1e-12},
                     {4, 0.7001}, {4, -0.7001}, {5, 0.4001}, {5, -0.4001},    {4, kNaN},
                     {5, -kInf},  {3, 1e300},   {1, -8.0}};
  std::uint64_t refused = 0;
  for (const Bad& b : bad) {
    model::Vec6 u = good;
    u[b.j] = b.value;
    EXPECT_FALSE(node.on_command(u, node.plant().time())) << "u[" << b.j << "] = " << b.value;
    EXPECT_EQ(node.refused_commands(), ++refused);
    node.step(node.plant().time() + 1e-3, true);
    EXPECT_EQ(node.applied_command(), good) << "u[" << b.j << "] = " << b.value;
    EXPECT_EQ(node.last().u_commanded, good);
  }
  // The limits themselves are valid.
  model::Vec6 edge_hi, edge_lo;
  edge_hi << 8, 8, 8, 8, 0.7, 0.4;
  edge_lo << 0, 0, 0, 0, -0.7, -0.4;
  EXPECT_TRUE(node.on_command(edge_hi, node.plant().time()));
  EXPECT_TRUE(node.on_command(edge_lo, node.plant().time()));
  EXPECT_EQ(node.refused_commands(), refused);
  EXPECT_EQ(v.u_max, edge_hi);
  EXPECT_EQ(v.u_min, edge_lo);
}

// Realtime, a command is judged by the measurement it answers, not by the controller's own seq:
// a duplicate, an answer to an older measurement, or one stamped before the last accepted one is
// refused, counted and never applied; a restarted controller (its seq back at 0) answering a
// newer measurement is taken.
TEST(PlantNodeCommands, DuplicateReorderedAndStaleCommandsAreRefusedCountedNeverApplied) {
  using Verdict = PlantNode::CommandVerdict;
  const model::VehicleParams v = model::default_vehicle_params();
  PlantNode node(v, plant_options(), {});
  for (int k = 0; k < 10; ++k) node.step(node.plant().time() + 1e-3, true);
  auto command = [](std::uint64_t seq, std::uint64_t measurement_seq, std::int64_t stamp_ns,
                    double f1) {
    msg::ActuatorCommand c{};
    c.seq = seq;
    c.measurement_seq = measurement_seq;
    c.stamp_ns = stamp_ns;
    c.u = {f1, 3.2, 3.3, 3.4, 0.1, -0.1};
    return c;
  };
  ASSERT_EQ(node.on_command(command(40, 5, 5'000'000, 3.1), false), Verdict::accepted);
  node.step(node.plant().time(), false);  // the failsafe is not the point
  EXPECT_EQ(node.applied_command()[0], 3.1);
  EXPECT_EQ(node.on_command(command(41, 5, 5'000'000, 2.0), false), Verdict::duplicate);
  EXPECT_EQ(node.on_command(command(42, 4, 4'000'000, 2.1), false), Verdict::stale);
  EXPECT_EQ(node.on_command(command(43, 6, 4'000'000, 2.2), false), Verdict::stale)
      << "a newer measurement_seq with an older plant stamp is not newer";
  EXPECT_EQ(node.on_command(command(39, 3, 3'000'000, 2.3), false), Verdict::stale);
  EXPECT_EQ(node.on_command(command(44, 1'000'000, 6'000'000, 2.4), false), Verdict::from_future)
      << "a measurement not published yet: taken, it would make every real command stale";
  node.step(node.plant().time(), false);  // the failsafe is not the point
  EXPECT_EQ(node.applied_command()[0], 3.1) << "a refused command was applied";
  EXPECT_EQ(node.duplicate_commands(), 1u);
  EXPECT_EQ(node.stale_commands(), 3u);
  EXPECT_EQ(node.refused_commands(), 0u) << "the invalid-value count is another one";
  EXPECT_EQ(node.fault_state(0).stale_commands, 4u);
  // A restarted controller: its own seq starts again at 0, the measurement it answers is newer.
  EXPECT_EQ(node.on_command(command(0, 7, 7'000'000, 3.5), false), Verdict::accepted);
  node.step(node.plant().time(), false);  // the failsafe is not the point
  EXPECT_EQ(node.applied_command()[0], 3.5);
}

// Garbage is not a heartbeat: a stream of refused commands lets the deadline run out; the loop
// continues when a valid stream returns, and refused ones in between change nothing.
TEST(PlantNodeCommands, RefusedCommandsInAClosedLoopDoNotDisturbItNorKeepItAlive) {
  ClosedLoop loop;
  for (int k = 0; k < 1000; ++k) loop.step();
  // Every other period a NaN command arrives in between valid ones: nothing changes.
  model::Vec6 nan_u = loop.last_u;
  nan_u[2] = kNaN;
  for (int k = 0; k < 1000; ++k) {
    if (k % 2 == 0) {
      EXPECT_FALSE(loop.node.on_command(nan_u, loop.now()));
    }
    loop.step();
    ASSERT_EQ(loop.node.failsafe_mode(), FailsafeMode::normal);
    ASSERT_EQ(loop.node.applied_command(), loop.last_u);
  }
  EXPECT_EQ(loop.node.refused_commands(), 500u);
  // Only out-of-limit commands for 10 periods: the deadline runs out.
  model::Vec6 high = loop.last_u;
  high[0] = 9.0;
  for (int k = 0; k < 10; ++k) {
    EXPECT_FALSE(loop.node.on_command(high, loop.now()));
    loop.silent_step();
  }
  EXPECT_EQ(loop.node.failsafe_mode(), FailsafeMode::holding);
  EXPECT_EQ(loop.node.refused_commands(), 510u);
  for (int k = 0; k < 1000; ++k) loop.step();
  EXPECT_EQ(loop.node.failsafe_mode(), FailsafeMode::normal);
  EXPECT_NEAR(loop.node.last().q_true[model::kZ], 1.0, 0.02);
}

// Faults and payload events apply at their plant time; clears at theirs.
TEST(PlantNodeEvents, FaultsClearsAndPayloadApplyAtTheirPlantTime) {
  const model::VehicleParams v = model::default_vehicle_params();
  PlantNode node(v, plant_options(), {});
  const model::Vec6 u = model::hover_inputs(v, false);
  msg::FaultCommand f;
  f.drag_ratio_gain = 1.0;  // a message default-initializes it to 0
  f.command_id = 7;
  f.action = 0;
  f.actuator = 1;  // rotor2
  f.loss = 0.3;
  f.at_ns = 200'000'000;  // 0.2 s
  ASSERT_TRUE(node.on_fault(f));
  EXPECT_EQ(node.last_command_id(), 7u);
  msg::FaultCommand servo = f;
  servo.command_id = 8;
  servo.actuator = 4;  // joint1
  servo.loss = 0.25;
  servo.at_ns = 300'000'000;
  servo.ramp_ns = 100'000'000;  // linear over 0.1 s
  ASSERT_TRUE(node.on_fault(servo));
  msg::FaultCommand clear;
  clear.drag_ratio_gain = 1.0;
  clear.command_id = 9;
  clear.action = 1;
  clear.actuator = 1;
  clear.at_ns = 500'000'000;
  ASSERT_TRUE(node.on_fault(clear));
  msg::FaultCommand clear_all;
  clear_all.drag_ratio_gain = 1.0;
  clear_all.command_id = 10;
  clear_all.action = 2;
  clear_all.at_ns = 600'000'000;
  ASSERT_TRUE(node.on_fault(clear_all));
  const msg::PayloadEvent attach = payload(11, true, 0.2, 250'000'000);
  const msg::PayloadEvent release = payload(12, false, 0.0, 450'000'000);
  ASSERT_TRUE(node.on_payload(attach));
  ASSERT_TRUE(node.on_payload(release));
  EXPECT_EQ(node.refused_events(), 0u);
  EXPECT_EQ(node.last_command_id(), 12u);

  // Step in lockstep (no failsafe); the sample after the step starting at t reports the gains at
  // the end of the step, the payload from the step starting at or after the event time.
  for (int k = 0; k < 700; ++k) {
    node.on_command(u, node.plant().time());
    const std::int64_t start_ns = node.plant().time_ns();
    const model::PlantSample& y = node.step(node.plant().time(), false);
    const std::int64_t end_ns = y.stamp_ns;
    ASSERT_EQ(end_ns - start_ns, 1'000'000);
    const double rotor2 = y.gains.thrust_efficiency[1];
    const double joint1 = y.gains.torque_efficiency[0];
    // rotor2: from 0.2 s until the clear applied before the step starting at 0.5 s.
    const bool r2_faulty = end_ns >= 200'000'000 && start_ns < 500'000'000;
    EXPECT_DOUBLE_EQ(rotor2, r2_faulty ? 0.7 : 1.0) << "step ending at " << end_ns;
    // joint1: ramp 0.3-0.4 s to 0.75, until the clear-all before the step starting at 0.6 s.
    double j1 = 1.0;
    if (start_ns < 600'000'000 && end_ns > 300'000'000) {
      const double p = std::clamp((static_cast<double>(end_ns) * 1e-9 - 0.3) / 0.1, 0.0, 1.0);
      j1 = 1.0 - 0.25 * p;
    }
    EXPECT_NEAR(joint1, j1, 1e-12) << "step ending at " << end_ns;
    const bool holding = start_ns >= 250'000'000 && start_ns < 450'000'000;
    EXPECT_EQ(y.payload_attached, holding) << "step starting at " << start_ns;
    if (holding) {
      EXPECT_DOUBLE_EQ(node.plant().payload_mass(), 0.2);
    }
  }
}

TEST(PlantNodeEvents, UnusableFaultAndPayloadValuesAreRefusedAndCounted) {
  const model::VehicleParams v = model::default_vehicle_params();
  PlantNode node(v, plant_options(), {});
  auto fault = [](std::uint8_t action, std::uint8_t actuator, double loss) {
    msg::FaultCommand f;
    f.drag_ratio_gain = 1.0;
    f.command_id = 1;
    f.action = action;
    f.actuator = actuator;
    f.loss = loss;
    return f;
  };
  std::vector<msg::FaultCommand> bad = {fault(0, 0, 1.5),  fault(0, 0, -0.1), fault(0, 2, kNaN),
                                        fault(0, 3, kInf), fault(0, 6, 0.2),  fault(3, 0, 0.2),
                                        fault(1, 9, 0.0),  fault(0, 200, 0.2)};
  msg::FaultCommand servo_drag = fault(0, 4, 0.2);
  servo_drag.drag_ratio_gain = 1.5;
  bad.push_back(servo_drag);
  msg::FaultCommand bad_drag = fault(0, 1, 0.2);
  bad_drag.drag_ratio_gain = kNaN;
  bad.push_back(bad_drag);
  msg::FaultCommand neg_ramp = fault(0, 1, 0.2);
  neg_ramp.ramp_ns = -5;
  bad.push_back(neg_ramp);
  msg::FaultCommand neg_duration = fault(0, 1, 0.2);
  neg_duration.duration_ns = -5;
  bad.push_back(neg_duration);
  std::uint64_t n = 0;
  for (const msg::FaultCommand& f : bad) {
    EXPECT_FALSE(node.on_fault(f))
        << "action " << int(f.action) << " actuator " << int(f.actuator) << " loss " << f.loss;
    EXPECT_EQ(node.refused_events(), ++n);
  }
  for (double m : {0.0, -0.1, kNaN, kInf, 1.5}) {
    EXPECT_FALSE(node.on_payload(payload(2, true, m, -1))) << m;
    EXPECT_EQ(node.refused_events(), ++n);
  }
  EXPECT_TRUE(node.on_payload(payload(3, false, kNaN, -1)));  // a release carries no mass
  // Nothing refused reached the plant.
  for (int k = 0; k < 5; ++k) node.step(node.plant().time(), false);
  EXPECT_TRUE(node.last().gains.nominal());
  EXPECT_FALSE(node.last().payload_attached);
  EXPECT_EQ(node.refused_events(), n);
}

// state_changed() is what makes the plant publish its fault state at once: true exactly in the
// steps where the gains, the payload or the failsafe mode changed, or an event was received.
TEST(PlantNodeEvents, StateChangedReportsOnlyChanges) {
  ClosedLoop loop;
  loop.step();
  loop.step();
  for (int k = 0; k < 100; ++k) {
    loop.step();
    EXPECT_FALSE(loop.node.state_changed()) << "plain hover step " << k;
  }
  msg::FaultCommand f;
  f.drag_ratio_gain = 1.0;
  f.actuator = 0;
  f.loss = 0.2;
  f.at_ns = loop.node.plant().time_ns() + 10'000'000;
  ASSERT_TRUE(loop.node.on_fault(f));
  loop.step();
  EXPECT_TRUE(loop.node.state_changed()) << "the step after an event was received";
  int changes = 0;
  for (int k = 0; k < 20; ++k) {
    loop.step();
    changes += loop.node.state_changed();
  }
  EXPECT_EQ(changes, 1) << "the step in which the fault starts";
  ASSERT_TRUE(
      loop.node.on_payload(payload(5, true, 0.15, loop.node.plant().time_ns() + 5'000'000)));
  loop.step();
  changes = 0;
  for (int k = 0; k < 20; ++k) {
    loop.step();
    changes += loop.node.state_changed();
  }
  EXPECT_EQ(changes, 1) << "the step in which the payload is attached";
  changes = 0;
  for (int k = 0; k < 40; ++k) {
    loop.silent_step();
    changes += loop.node.state_changed();
  }
  EXPECT_EQ(changes, 2) << "holding, then safe descent";
  loop.step();
  EXPECT_TRUE(loop.node.state_changed()) << "back to normal";
  loop.step();
  EXPECT_FALSE(loop.node.state_changed());
  model::Vec6 bad = loop.last_u;
  bad[3] = kNaN;
  EXPECT_FALSE(loop.node.on_command(bad, loop.now()));
  loop.step();
  EXPECT_TRUE(loop.node.state_changed()) << "a refused command is reported at once";
  loop.step();
  EXPECT_FALSE(loop.node.state_changed());
}

// The failsafe in the paper scenario's worst state: the 150 g payload held with the arm out
// (theta1 = 0.3, theta2 = -0.3 rad) and rotors 1 and 3 at 80 % and 70 % (compensated by the
// controller until it stops). The safe descent must still be slow and level, the arm held: its
// trim comes from the controller's recent commands and integral terms adapt it.
TEST(PlantNodeFailsafe, DescendsSlowlyAndLevelWithPayloadAndRotorFaults) {
  ClosedLoop loop;
  loop.zeta_ref << 0, 0, 1, 0, 0.3, -0.3;
  ASSERT_TRUE(loop.node.on_payload(payload(1, true, 0.150, 200'000'000)));
  msg::FaultCommand f;
  f.drag_ratio_gain = 1.0;
  f.actuator = 0;
  f.loss = 0.2;
  f.at_ns = 1'000'000'000;
  ASSERT_TRUE(loop.node.on_fault(f));
  f.actuator = 2;
  f.loss = 0.3;
  f.at_ns = 2'000'000'000;
  ASSERT_TRUE(loop.node.on_fault(f));
  for (int k = 0; k < 5000; ++k) loop.step();
  ASSERT_NEAR(loop.node.last().q_true[model::kZ], 1.0, 0.02);
  while (loop.node.failsafe_mode() != FailsafeMode::safe_descent) loop.silent_step();
  const DescentStats d = watch_descent(loop, 1.5, 5.0);
  std::printf(
      "[ failsafe ] payload + rotor faults: vz after 1.5 s %.3f m/s, in [%.3f, %.3f] "
      "over 1.5-5 s, max |tilt| %.4f rad, max joint drift %.4f rad, max |yaw rate| "
      "%.4f rad/s\n",
      d.vz_settled, d.vz_min, d.vz_max, d.max_tilt, d.max_joint_dev, d.max_yaw_rate);
  EXPECT_GT(d.vz_min, -loop.failsafe.descent_rate_mps - 0.1);
  EXPECT_LT(d.vz_max, -loop.failsafe.descent_rate_mps + 0.1);
  EXPECT_LT(d.max_tilt, 0.1);
  EXPECT_LT(d.max_joint_dev, 0.05);
  EXPECT_LT(d.max_yaw_rate, 0.1);
  EXPECT_TRUE(d.limits_ok);
}

// The plant's log line of what the controller is not told: the plant's own vehicle only when it
// is another file (the same file by another path is not), each unmodelled effect by its values.
TEST(DescribePlantEffects, NamesOnlyWhatThePlantDoesThatTheControllerIsNotTold) {
  const std::string dir = std::string(AMSYS_SOURCE_DIR) + "/deploy/config/";
  const model::VehicleParams nominal = model::load_vehicle_params(dir + "vehicle.yaml");
  const model::VehicleParams same_by_another_path =
      model::load_vehicle_params(dir + "vehicles/../vehicle.yaml");
  const model::VehicleParams heavy =
      model::load_vehicle_params(dir + "vehicles/heavy-battery.yaml");
  model::PlantOptions none;
  EXPECT_EQ(runtime::describe_plant_effects(none, nominal, nominal), "");
  EXPECT_EQ(runtime::describe_plant_effects(none, same_by_another_path, nominal), "");
  EXPECT_EQ(runtime::describe_plant_effects(none, heavy, nominal),
            "plant vehicle " + dir + "vehicles/heavy-battery.yaml");
  model::PlantOptions lagged;
  lagged.lag.rotor_up_s = 0.025;
  lagged.lag.rotor_down_s = 0.05;
  lagged.sensor_delay_steps = 2;
  lagged.command_delay_steps = 3;
  EXPECT_EQ(runtime::describe_plant_effects(lagged, nominal, nominal),
            "rotor lag 25/50 ms, delay 2+3 periods (measurement+command)");
}
