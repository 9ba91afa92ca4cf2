#include <gtest/gtest.h>

#include <cmath>

#include "amsys/planning/planner.hpp"
#include "amsys/planning/quintic.hpp"
#include "amsys/planning/trajectory.hpp"

using namespace amsys::planning;

TEST(PlanningQuintic, RestToRestBoundaryValuesAreExact) {
  const QuinticSegment s = QuinticSegment::rest_to_rest(5.0, 6.0, 0.1, 0.4);
  const AxisState a = s.sample(5.0), b = s.sample(11.0);
  EXPECT_EQ(a.p, 0.1);
  EXPECT_EQ(a.v, 0.0);
  EXPECT_EQ(a.a, 0.0);
  EXPECT_EQ(b.p, 0.4);
  EXPECT_EQ(b.v, 0.0);
  EXPECT_EQ(b.a, 0.0);
  // Just inside the ends the polynomial itself meets the boundary values (no jump at the clamp).
  const AxisState a1 = s.sample(5.0 + 1e-9), b1 = s.sample(11.0 - 1e-9);
  EXPECT_NEAR(a1.p, 0.1, 1e-15);
  EXPECT_NEAR(b1.p, 0.4, 1e-15);
  EXPECT_NEAR(a1.v, 0.0, 1e-12);
  EXPECT_NEAR(b1.v, 0.0, 1e-12);
  EXPECT_NEAR(a1.a, 0.0, 1e-8);
  EXPECT_NEAR(b1.a, 0.0, 1e-8);
  // Holds outside the segment.
  EXPECT_EQ(s.sample(-3.0).p, 0.1);
  EXPECT_EQ(s.sample(100.0).p, 0.4);
}

TEST(PlanningQuintic, RestToRestPeaksMatchTheClosedForm) {
  const double delta = -0.3, t = 6.0;
  const QuinticSegment s = QuinticSegment::rest_to_rest(0.0, t, 0.0, delta);
  double vmax = 0.0, amax = 0.0, t_vmax = 0.0, t_amax = 0.0;
  for (int k = 0; k <= 600000; ++k) {
    const double tt = t * k / 600000.0;
    const AxisState x = s.sample(tt);
    if (std::abs(x.v) > vmax) vmax = std::abs(x.v), t_vmax = tt;
    if (std::abs(x.a) > amax) amax = std::abs(x.a), t_amax = tt;
  }
  // docs/control.md §2.7: |q̇|max = 1.875 |Δ|/T at s = 0.5; |q̈|max = (10/√3) |Δ|/T² at
  // s = 0.5 ∓ √3/6.
  EXPECT_NEAR(vmax, 1.875 * std::abs(delta) / t, 1e-12);
  EXPECT_NEAR(t_vmax / t, 0.5, 1e-5);
  EXPECT_NEAR(amax, 10.0 / std::sqrt(3.0) * std::abs(delta) / (t * t), 1e-9);
  const double s_amax = t_amax / t;
  EXPECT_NEAR(std::min(std::abs(s_amax - (0.5 - std::sqrt(3.0) / 6.0)),
                       std::abs(s_amax - (0.5 + std::sqrt(3.0) / 6.0))),
              0.0, 1e-5);
  // Midpoint position is half-way by symmetry.
  EXPECT_NEAR(s.sample(t / 2).p, delta / 2, 1e-15);
}

TEST(PlanningQuintic, GeneralBoundaryValuesAreMetAtBothEnds) {
  const AxisState start{0.2, -0.5, 3.0}, end{-1.0, 0.25, -2.0};
  const QuinticSegment s(1.0, 2.5, start, end);
  // Evaluate the polynomial right at the ends (not the clamp) through a tiny offset.
  const AxisState a = s.sample(1.0 + 1e-12), b = s.sample(3.5 - 1e-12);
  EXPECT_NEAR(a.p, start.p, 1e-11);
  EXPECT_NEAR(a.v, start.v, 1e-10);
  EXPECT_NEAR(a.a, start.a, 1e-8);
  EXPECT_NEAR(b.p, end.p, 1e-11);
  EXPECT_NEAR(b.v, end.v, 1e-10);
  EXPECT_NEAR(b.a, end.a, 1e-8);
  // Velocity is the derivative of position, acceleration of velocity (central differences).
  const double h = 1e-5, tm = 2.1;
  EXPECT_NEAR((s.sample(tm + h).p - s.sample(tm - h).p) / (2 * h), s.sample(tm).v, 1e-8);
  EXPECT_NEAR((s.sample(tm + h).v - s.sample(tm - h).v) / (2 * h), s.sample(tm).a, 1e-7);
  EXPECT_THROW(QuinticSegment(0.0, -1.0, start, end), std::invalid_argument);
}

TEST(PlanningTrajectory, SamplesTheSegmentInForceAndHoldsBetweenMoves) {
  Vec6 a = Vec6::Zero(), b, c;
  a[2] = 1.0;
  b << 0.3, 0.2, 1.2, 0.3, 0.3, -0.3;
  c = a;
  Trajectory traj(TrajectorySegment::hold(0.0, a));
  traj.add(TrajectorySegment::rest_to_rest(5.0, 6.0, a, b));
  traj.add(TrajectorySegment::rest_to_rest(60.0, 6.0, b, c));
  EXPECT_EQ(traj.sample(-1.0).position, a);
  EXPECT_EQ(traj.sample(4.999).position, a);
  EXPECT_EQ(traj.sample(30.0).position, b);
  EXPECT_EQ(traj.sample(30.0).velocity, Vec6::Zero());
  EXPECT_EQ(traj.sample(70.0).position, c);
  EXPECT_NEAR((traj.sample(8.0).position - 0.5 * (a + b)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(traj.sample(8.0).velocity[0], 1.875 * 0.3 / 6.0, 1e-15);
  EXPECT_THROW(Trajectory().sample(0.0), std::logic_error);
}

TEST(PlanningTrajectory, ANewSegmentSupersedesTheLaterOnes) {
  Vec6 a = Vec6::Zero(), b = Vec6::Constant(1.0);
  Trajectory traj(TrajectorySegment::hold(0.0, a));
  traj.add(TrajectorySegment::rest_to_rest(10.0, 5.0, a, b));
  traj.add(TrajectorySegment::rest_to_rest(20.0, 5.0, b, a));
  traj.add(TrajectorySegment::rest_to_rest(12.0, 5.0, traj.sample(12.0).position, a));
  ASSERT_EQ(traj.segments().size(), 3u);
  EXPECT_EQ(traj.segments().back().t0_s, 12.0);
  EXPECT_EQ(traj.sample(30.0).position, a);
}

TEST(PlanningTrajectory, SegmentsRebuiltOnTheOtherSideSampleBitIdentically) {
  Vec6 a = Vec6::Zero(), b;
  b << 0.3, 0.2, 1.2, 0.3, 0.3, -0.3;
  Trajectory sender(TrajectorySegment::hold(0.0, a));
  sender.add(TrajectorySegment::rest_to_rest(5.0, 6.0, a, b));
  ZetaReference mid = sender.sample(7.3);
  sender.add(TrajectorySegment::from_state(7.3, 4.0, mid, a));
  Trajectory receiver;
  for (const TrajectorySegment& s : sender.segments()) {
    TrajectorySegment copy;  // as if field by field from a message
    copy.t0_s = s.t0_s;
    copy.duration_s = s.duration_s;
    copy.p0 = s.p0, copy.v0 = s.v0, copy.a0 = s.a0, copy.pf = s.pf, copy.vf = s.vf, copy.af = s.af;
    receiver.add(copy);
  }
  for (double t = 0.0; t < 15.0; t += 0.001) {
    const ZetaReference x = sender.sample(t), y = receiver.sample(t);
    ASSERT_EQ(x.position, y.position) << t;
    ASSERT_EQ(x.velocity, y.velocity) << t;
    ASSERT_EQ(x.acceleration, y.acceleration) << t;
  }
}

TEST(PlanningPlanner, GoalBecomesARestToRestMoveToTheIkSolution) {
  const ArmGeometry arm;
  Vec6 start = Vec6::Zero(), target;
  start[2] = 1.0;
  target << 0.3, 0.2, 1.2, 0.3, 0.3, -0.3;
  Planner planner(arm, 0.0, start);
  const TrajectorySegment& seg =
      planner.plan(TaskGoal{5.0, 6.0, hover_end_effector_pose(arm, target)});
  EXPECT_EQ(seg.p0, start);
  EXPECT_LT((seg.pf - target).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(seg.v0, Vec6::Zero());
  EXPECT_EQ(seg.vf, Vec6::Zero());
  EXPECT_EQ(planner.sample(11.0).position, seg.pf);
}

TEST(PlanningPlanner, AGoalInterruptingAMoveStartsFromItsCurrentState) {
  const ArmGeometry arm;
  Vec6 start = Vec6::Zero(), target;
  start[2] = 1.0;
  target << 0.3, 0.2, 1.2, 0.3, 0.3, -0.3;
  Planner planner(arm, 0.0, start);
  planner.plan(TaskGoal{5.0, 6.0, hover_end_effector_pose(arm, target)});
  const ZetaReference before = planner.sample(8.0);
  const TrajectorySegment& seg =
      planner.plan(TaskGoal{8.0, 4.0, hover_end_effector_pose(arm, start)});
  EXPECT_EQ(seg.p0, before.position);
  EXPECT_EQ(seg.v0, before.velocity);
  EXPECT_GT(seg.v0.norm(), 0.01);
  // Continuous position and velocity across the switch.
  const ZetaReference l = planner.sample(8.0 - 1e-7), r = planner.sample(8.0 + 1e-7);
  EXPECT_LT((l.position - r.position).norm(), 1e-6);
  EXPECT_LT((l.velocity - r.velocity).norm(), 1e-5);
  EXPECT_LT((planner.sample(12.0).position - start).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PlanningPlanner, UnreachableGoalIsRefused) {
  const ArmGeometry arm;
  Vec6 singular;
  singular << 0.0, 0.0, 1.0, 0.0, 1.5707963267948966, 0.0;
  Planner planner(arm, 0.0, Vec6::Zero());
  EXPECT_THROW(planner.plan(TaskGoal{1.0, 2.0, hover_end_effector_pose(arm, singular)}),
               PlanningError);
}
