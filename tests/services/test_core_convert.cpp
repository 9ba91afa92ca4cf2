// The one conversion between messages and core types (amsys/runtime/convert.hpp) and the message-
// level nodes around it, without DDS: what the services and amsys-sim both rely on.
#include <gtest/gtest.h>

#include <cmath>

#include "amsys/runtime/controller_node.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/estimator_node.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/util/time.hpp"
#include "core_loop.hpp"

using namespace amsys;

// The planner's segments reach the controller and the recorder exactly: scenario times (whole
// and decimal seconds) come back bit for bit, and every boundary value in its place.
TEST(TrajectoryMessage, SegmentsRoundTripExactlyWithScenarioTimes) {
  for (const double t0 : {0.0, 0.1, 5.0, 12.345, 60.0, 69.999}) {
    for (const double duration : {0.5, 3.0, 6.0, 7.25}) {
      planning::TrajectorySegment s;
      s.t0_s = t0;
      s.duration_s = duration;
      for (int i = 0; i < 6; ++i) {
        s.p0[i] = 0.1 * i - 0.3;
        s.v0[i] = -0.01 * i;
        s.a0[i] = 0.002 * i;
        s.pf[i] = 1.0 + i;
        s.vf[i] = 0.5 * i;
        s.af[i] = -0.25 * i;
      }
      msg::TrajectorySegment m{};
      runtime::fill_segment(m, s);
      const planning::TrajectorySegment back = runtime::segment_from_message(m);
      EXPECT_EQ(back.t0_s, t0);
      EXPECT_EQ(back.duration_s, duration);
      EXPECT_EQ(back.p0, s.p0);
      EXPECT_EQ(back.v0, s.v0);
      EXPECT_EQ(back.a0, s.a0);
      EXPECT_EQ(back.pf, s.pf);
      EXPECT_EQ(back.vf, s.vf);
      EXPECT_EQ(back.af, s.af);
    }
  }
}

// The scenario's schedule as the supervisor publishes it: goals, then faults and payload events
// in the scenario's order, one seq across all, command ids from 1001, actions by name.
TEST(Schedule, PaperScenarioBecomesItsMessagesInOrder) {
  const planning::Scenario sc =
      planning::load_scenario(test::kRoot + "/deploy/scenarios/paper.yaml");
  const runtime::Schedule s = runtime::scenario_schedule(sc);
  ASSERT_EQ(s.goals.size(), sc.goals.size());
  ASSERT_EQ(s.faults.size() + s.payloads.size(), sc.events.size());
  for (std::size_t i = 0; i < s.goals.size(); ++i) {
    EXPECT_EQ(s.goals[i].seq, i);
    EXPECT_EQ(s.goals[i].goal_id, i + 1);
    EXPECT_EQ(util::seconds(s.goals[i].start_ns), sc.goals[i].start_s);
    EXPECT_EQ(runtime::goal_from_message(s.goals[i], 0.0).pose.rotation, sc.goals[i].pose.rotation);
  }
  std::size_t f = 0, p = 0;
  std::uint32_t id = 1000;
  for (const planning::ScenarioEvent& e : sc.events) {
    const bool fault =
        e.type == planning::EventType::kFault || e.type == planning::EventType::kFaultClear;
    if (fault) {
      const msg::FaultCommand& c = s.faults[f++];
      EXPECT_EQ(c.command_id, ++id);
      EXPECT_EQ(util::seconds(c.at_ns), e.time_s);
      if (e.type == planning::EventType::kFault) {
        EXPECT_EQ(c.action, static_cast<std::uint8_t>(msg::FaultAction::inject));
        EXPECT_EQ(c.actuator, e.fault.actuator);
        EXPECT_EQ(c.loss, e.fault.loss);
        const model::FaultSpec spec = runtime::fault_spec(c, 0.0);
        EXPECT_EQ(spec.start_s, e.time_s);
        EXPECT_EQ(spec.loss, e.fault.loss);
      }
    } else {
      const msg::PayloadEvent& m = s.payloads[p++];
      EXPECT_EQ(m.command_id, ++id);
      const bool attach = e.type == planning::EventType::kPayloadAttach;
      EXPECT_EQ(m.action, static_cast<std::uint8_t>(attach ? msg::PayloadAction::attach
                                                           : msg::PayloadAction::release));
      EXPECT_EQ(m.mass_kg, e.payload_kg);
    }
  }
  const runtime::Schedule none = runtime::scenario_schedule(sc, false, false);
  EXPECT_TRUE(none.faults.empty());
  EXPECT_TRUE(none.payloads.empty());
  EXPECT_EQ(none.goals.size(), sc.goals.size());
}

// A fault command that says "at once" starts at the plant time given.
TEST(Schedule, FaultAtOnceStartsAtPlantTime) {
  msg::FaultCommand c{};
  c.at_ns = -1;
  c.loss = 0.2;
  EXPECT_EQ(runtime::fault_spec(c, 12.5).start_s, 12.5);
}

// Plans come back as the planner made them; a newer plan replaces the one in use only once all of
// its segments are in, an older one is ignored, one that does not form a trajectory is dropped.
TEST(PlanAssembler, TakesCompletePlansNewestFirst) {
  runtime::PlannerService planner(model::default_vehicle_params(), runtime::default_initial_zeta());
  const planning::Scenario sc =
      planning::load_scenario(test::kRoot + "/deploy/scenarios/paper.yaml");
  const runtime::Schedule s = runtime::scenario_schedule(sc);
  runtime::PlanAssembler a;
  const auto first = planner.plan();
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(a.add(first[0]));
  std::string why;
  const auto second = planner.on_goal(s.goals[0], why);
  ASSERT_EQ(second.size(), 2u) << why;
  EXPECT_FALSE(a.add(second[1])) << "incomplete";
  EXPECT_EQ(a.plan_id(), 1u);
  EXPECT_TRUE(a.add(second[0]));
  EXPECT_EQ(a.plan_id(), 2u);
  EXPECT_FALSE(a.add(first[0])) << "older";
  for (const double t : {0.0, 5.0, 7.3, 11.0, 20.0}) {
    const planning::ZetaReference want = planner.planner().sample(t);
    const planning::ZetaReference got = a.trajectory().sample(t);
    EXPECT_EQ(got.position, want.position) << t;
    EXPECT_EQ(got.velocity, want.velocity) << t;
    EXPECT_EQ(got.acceleration, want.acceleration) << t;
  }
  msg::TrajectorySegment bad = second[0];
  bad.plan_id = 9;
  bad.segment_count = 1;
  bad.p0[0] = std::nan("");
  EXPECT_FALSE(a.add(bad));
  EXPECT_EQ(a.plans_dropped(), 1u);
  EXPECT_EQ(a.plan_id(), 2u);
  // Sizes the type allows but no plan has: no segment at all, a segment outside its plan.
  msg::TrajectorySegment empty = second[0];
  empty.plan_id = 10;
  empty.segment_count = 0;
  EXPECT_FALSE(a.add(empty)) << "a plan of no segment would replace the plan in use";
  msg::TrajectorySegment outside = second[0];
  outside.plan_id = 11;
  outside.segment_count = 1;
  outside.segment_id = 3;
  EXPECT_FALSE(a.add(outside));
  EXPECT_EQ(a.plans_dropped(), 3u);
  EXPECT_EQ(a.plan_id(), 2u);
}

// A goal written again (a restarted supervisor replays its schedule) is planned once only; a
// goal "now" is new each time.
TEST(PlannerService, AGoalWrittenAgainIsNotPlannedAgain) {
  runtime::PlannerService planner(model::default_vehicle_params(), runtime::default_initial_zeta());
  const planning::Scenario sc =
      planning::load_scenario(test::kRoot + "/deploy/scenarios/paper.yaml");
  const runtime::Schedule s = runtime::scenario_schedule(sc);
  planner.plan();
  std::string why;
  ASSERT_FALSE(planner.repeated(s.goals[0]));
  ASSERT_FALSE(planner.on_goal(s.goals[0], why).empty()) << why;
  msg::TaskGoal again = s.goals[0];
  again.seq += 7;  // another writer's counter and stamp: still the same goal
  again.stamp_ns += 1000;
  EXPECT_TRUE(planner.repeated(again));
  msg::TaskGoal moved = s.goals[0];
  moved.start_ns += 1'000'000;
  EXPECT_FALSE(planner.repeated(moved)) << "another start time is another goal";
  msg::TaskGoal now = s.goals[0];
  now.start_ns = -1;
  EXPECT_FALSE(planner.repeated(now));
  EXPECT_EQ(planner.repeated_goals(), 1u);
}

// A goal the arm cannot reach is refused and counted; the plan in use stays.
TEST(PlannerService, UnreachableGoalIsRefused) {
  runtime::PlannerService planner(model::default_vehicle_params(), runtime::default_initial_zeta());
  planner.plan();
  msg::TaskGoal g{};
  g.start_ns = 1'000'000'000;
  g.duration_ns = 2'000'000'000;
  g.rotation = {1, 1, 1, 1, 1, 1, 1, 1, 1};  // not a rotation
  std::string why;
  EXPECT_TRUE(planner.on_goal(g, why).empty());
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(planner.refused_goals(), 1u);
  EXPECT_EQ(planner.plans(), 1u);
}

// The estimator and the controller at message level, in the order of lockstep: refused inputs
// are counted and answered with nothing; a re-sent measurement or estimate is answered with what
// was already made; lockstep holds measurement k until the command of k - 1 is in.
TEST(MessageNodes, LockstepProtocolOfEstimatorAndController) {
  const model::VehicleParams v = model::default_vehicle_params();
  auto design = std::make_shared<const control::ControllerDesign>(test::tuned_profile(), v);
  runtime::EstimatorService est(design, true);
  runtime::ControllerService ctrl(design, 1);
  runtime::PlannerService planner(v, runtime::default_initial_zeta());
  msg::Measurement m{0, 0, {0, 0, 1, 0, 0, 0, 0, 0}};
  // No plan yet: no answer.
  const msg::StateEstimate* e0 = est.on_measurement(m);
  ASSERT_NE(e0, nullptr);
  EXPECT_EQ(ctrl.on_estimate(*e0).command, nullptr);
  EXPECT_EQ(ctrl.skipped_before_plan(), 1u);
  for (const auto& s : planner.plan()) ctrl.on_segment(s);
  const runtime::ControllerService::Answer a0 = ctrl.on_estimate(*e0);
  ASSERT_NE(a0.command, nullptr);
  ASSERT_NE(a0.status, nullptr);
  EXPECT_EQ(a0.command->measurement_seq, 0u);
  const msg::ActuatorCommand c0 = *a0.command;
  // The same estimate again: the same command, no new step.
  const runtime::ControllerService::Answer again = ctrl.on_estimate(*e0);
  ASSERT_NE(again.command, nullptr);
  EXPECT_EQ(*again.command, c0);
  EXPECT_EQ(ctrl.steps(), 1u);
  // Measurement 1 before command 0 reached the estimator: held, then answered by the command.
  msg::Measurement m1{1, 1'000'000, m.q};
  EXPECT_EQ(est.on_measurement(m1), nullptr);
  const msg::StateEstimate* e1 = est.on_command(c0);
  ASSERT_NE(e1, nullptr);
  EXPECT_EQ(e1->measurement_seq, 1u);
  EXPECT_EQ(est.on_measurement(m1)->measurement_seq, 1u) << "re-sent: answered again";
  EXPECT_EQ(est.duplicates(), 1u);
  // Bad values are refused and counted, never answered.
  msg::Measurement bad = m1;
  bad.seq = 2;
  bad.q[3] = std::nan("");
  EXPECT_EQ(est.on_measurement(bad), nullptr);
  EXPECT_EQ(est.refused_measurements(), 1u);
  msg::ActuatorCommand huge = c0;
  huge.u[0] = 1e9;
  EXPECT_EQ(est.on_command(huge), nullptr);
  EXPECT_EQ(est.refused_commands(), 1u);
  msg::StateEstimate nan_est = *e1;
  nan_est.qd[0] = std::nan("");
  EXPECT_EQ(ctrl.on_estimate(nan_est).command, nullptr);
  EXPECT_EQ(ctrl.refused_estimates(), 1u);
  // What each refused is told on its next output, for the supervisor's Health.
  const msg::ActuatorCommand c1 = *ctrl.on_estimate(*e1).command;
  ASSERT_EQ(est.on_measurement(msg::Measurement{2, 2'000'000, m.q}), nullptr) << "held for c1";
  const msg::StateEstimate* e2 = est.on_command(c1);
  ASSERT_NE(e2, nullptr);
  EXPECT_EQ(e2->refused_inputs, 2u) << "one measurement and one command";
  EXPECT_EQ(ctrl.on_estimate(*e2).command->refused_inputs, 1u);
}

// A refused goal: the plan in use goes out again, same id and segments, with the count.
TEST(PlannerService, ARefusedGoalSendsThePlanInUseAgainWithTheCount) {
  runtime::PlannerService planner(model::default_vehicle_params(), runtime::default_initial_zeta());
  EXPECT_TRUE(planner.plan_again().empty()) << "no plan yet";
  const std::vector<msg::TrajectorySegment> first = planner.plan();
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].refused_goals, 0u);
  msg::TaskGoal g{};
  g.start_ns = 1'000'000'000;
  g.position = {std::nan(""), 0, 1};
  g.rotation = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::string why;
  ASSERT_TRUE(planner.on_goal(g, why).empty());
  const std::vector<msg::TrajectorySegment> again = planner.plan_again();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].plan_id, first[0].plan_id);
  EXPECT_EQ(again[0].p0, first[0].p0);
  EXPECT_EQ(again[0].refused_goals, 1u);
  runtime::PlanAssembler controller_plan;
  EXPECT_TRUE(controller_plan.add(first[0]));
  EXPECT_FALSE(controller_plan.add(again[0])) << "a controller that has the plan takes nothing";
  EXPECT_EQ(controller_plan.plans_dropped(), 0u);
}

// A foreign measurement numbered far ahead (or a restarted plant counting from 0): the real,
// lower-numbered stream is old at first, then followed after StreamBack::kRun samples in a row; a
// re-sent one (the same number again) never makes a run.
TEST(MessageNodes, AStreamThatGoesBackIsFollowedAfterAShortRun) {
  runtime::StreamBack back;
  for (int i = 0; i < 10; ++i) EXPECT_FALSE(back.old(7)) << "the same seq again is a re-send";
  for (std::uint64_t k = 1; k < runtime::StreamBack::kRun; ++k) EXPECT_FALSE(back.old(k));
  EXPECT_TRUE(back.old(runtime::StreamBack::kRun));
  EXPECT_EQ(back.times(), 1u);

  const model::VehicleParams v = model::default_vehicle_params();
  auto design = std::make_shared<const control::ControllerDesign>(test::tuned_profile(), v);
  runtime::EstimatorService est(design, false);
  runtime::ControllerService ctrl(design, 1);
  runtime::PlannerService planner(v, runtime::default_initial_zeta());
  for (const auto& s : planner.plan()) ctrl.on_segment(s);
  const msg::F64x8 q{0, 0, 1, 0, 0, 0, 0, 0};
  auto measurement = [&](std::uint64_t k) {
    return msg::Measurement{k, static_cast<std::int64_t>(k) * 1'000'000, q};
  };
  for (std::uint64_t k = 0; k < 10; ++k) {
    const msg::StateEstimate* e = est.on_measurement(measurement(k));
    ASSERT_NE(e, nullptr);
    ASSERT_NE(ctrl.on_estimate(*e).command, nullptr);
  }
  // A foreign sample numbered 1000: taken, as any newer one is.
  const msg::StateEstimate* forged = est.on_measurement(measurement(1000));
  ASSERT_NE(forged, nullptr);
  ASSERT_NE(ctrl.on_estimate(*forged).command, nullptr);
  // The real stream goes on at 10, 11, ...: old for kRun - 1 samples, then followed.
  std::uint64_t k = 10;
  for (; k < 10 + runtime::StreamBack::kRun - 1; ++k) {
    EXPECT_EQ(est.on_measurement(measurement(k)), nullptr) << k;
  }
  for (; k < 30; ++k) {
    const msg::StateEstimate* e = est.on_measurement(measurement(k));
    ASSERT_NE(e, nullptr) << "the real stream is followed from seq " << k;
    EXPECT_EQ(e->measurement_seq, k);
  }
  EXPECT_EQ(est.streams_followed(), 1u);
  // The controller, fed estimates of the real stream after the forged one: the same.
  std::uint64_t answered = 0;
  for (std::uint64_t j = 10; j < 30; ++j) {
    msg::StateEstimate e = *forged;
    e.measurement_seq = j;
    e.stamp_ns = static_cast<std::int64_t>(j) * 1'000'000;
    const runtime::ControllerService::Answer a = ctrl.on_estimate(e);
    if (a.command != nullptr) {
      EXPECT_EQ(a.command->measurement_seq, j);
      ++answered;
    }
  }
  EXPECT_EQ(answered, 20u - (runtime::StreamBack::kRun - 1));
  EXPECT_EQ(ctrl.streams_followed(), 1u);
}
