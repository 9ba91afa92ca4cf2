#pragma once

#include <stdexcept>

#include "amsys/planning/kinematics.hpp"
#include "amsys/planning/trajectory.hpp"

namespace amsys::planning {

// A timed end-effector goal: reach `pose` (at hover attitude) by a quintic move that starts at
// `start_s` (plant time) and lasts `duration_s`.
struct TaskGoal {
  double start_s = 0.0;
  double duration_s = 0.0;
  EndEffectorPose pose;
};

// A goal the planner cannot turn into a trajectory (singular or not a rotation).
class PlanningError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The planner core: goals in, trajectory segments out. Each goal is solved by the point-to-point
// IK and joined by a quintic in ζ that starts from the reference state at the goal's start time
// (rest-to-rest when the previous move has ended, general boundary values when a goal interrupts
// a move) and ends at rest on the IK solution.
class Planner {
 public:
  Planner(const ArmGeometry& arm, double t0_s, const Vec6& initial_zeta);

  // Returns the segment added to the trajectory; throws PlanningError.
  const TrajectorySegment& plan(const TaskGoal& goal);

  const Trajectory& trajectory() const { return trajectory_; }
  ZetaReference sample(double t_s) const { return trajectory_.sample(t_s); }
  const ArmGeometry& arm() const { return arm_; }

 private:
  ArmGeometry arm_;
  Trajectory trajectory_;
};

}  // namespace amsys::planning
