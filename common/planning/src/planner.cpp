#include "amsys/planning/planner.hpp"

#include <cmath>
#include <string>

namespace amsys::planning {

Planner::Planner(const ArmGeometry& arm, double t0_s, const Vec6& initial_zeta) : arm_(arm) {
  trajectory_.add(TrajectorySegment::hold(t0_s, initial_zeta));
}

const TrajectorySegment& Planner::plan(const TaskGoal& goal) {
  if (!std::isfinite(goal.start_s) || !std::isfinite(goal.duration_s) || goal.duration_s < 0.0) {
    throw PlanningError("goal needs a finite start time and a duration >= 0");
  }
  const ZetaReference from = trajectory_.sample(goal.start_s);
  const std::optional<Vec6> target = inverse_kinematics(arm_, goal.pose, from.position[kYaw]);
  if (!target) {
    throw PlanningError(
        "goal at t = " + std::to_string(goal.start_s) +
        " s is not reachable (link 1 horizontal, or the rotation is not a rotation)");
  }
  trajectory_.add(TrajectorySegment::from_state(goal.start_s, goal.duration_s, from, *target));
  return trajectory_.segments().back();
}

}  // namespace amsys::planning
