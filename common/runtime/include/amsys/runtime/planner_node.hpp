#pragma once
// The planner service at message level: task goals in, plans out (every segment of the current
// trajectory, one plan id per change, so that a late or restarted controller gets the whole plan
// from the transient-local topic). The IK and the quintics are planning::Planner's.

#include <cstdint>
#include <vector>

#include "amsys/model/params.hpp"
#include "amsys/planning/planner.hpp"
#include "amsys/transport/messages.hpp"

namespace amsys::runtime {

// The configuration q of ζ = [x y z ψ θ1 θ2] at hover attitude (θ = φ = 0): where the planner's
// references put the vehicle, the plant's initial state, the reference end-effector pose.
model::Vec8 q_of_zeta(const planning::Vec6& zeta);

// The arm geometry of the closed-form IK, from the vehicle; throws ConfigError when the vehicle's
// DH table is not the topology the closed form assumes (checked against the model's FK; see
// docs/model.md, "3.2 Arm").
planning::ArmGeometry arm_geometry(const model::VehicleParams& params);

// The configuration of a goal-free hover: z = 1 m, arm hanging (when no scenario says otherwise).
planning::Vec6 default_initial_zeta();

class PlannerService {
 public:
  PlannerService(const model::VehicleParams& vehicle, const planning::Vec6& initial_zeta);

  // The current trajectory as a new plan (the first: the hold at the start).
  std::vector<msg::TrajectorySegment> plan();
  // The plan in use once more, same plan id (a controller that has it takes nothing from it),
  // carrying the refusal count of now: how a refused goal reaches the supervisor's Health at
  // once. Empty before the first plan.
  std::vector<msg::TrajectorySegment> plan_again();
  // A goal: the new plan, or nothing when the goal is refused (counted; `why` says why).
  std::vector<msg::TrajectorySegment> on_goal(const msg::TaskGoal& g, std::string& why);
  // Whether this goal (same id, start, duration and pose) has been planned already: a goal
  // written again, e.g. by a restarted supervisor replaying its schedule. Planned once only, so
  // a repeat makes no new plan (counted in repeated_goals()).
  bool repeated(const msg::TaskGoal& g);
  // Plant time, for goals that say "now" (start_ns < 0).
  void on_plant_time(std::int64_t stamp_ns) { plant_ns_ = std::max(plant_ns_, stamp_ns); }

  const planning::Planner& planner() const { return planner_; }
  std::uint32_t plans() const { return plan_id_; }
  std::uint64_t refused_goals() const { return refused_; }
  std::uint64_t repeated_goals() const { return repeated_; }

 private:
  planning::Planner planner_;
  std::uint32_t plan_id_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t refused_ = 0;
  std::uint64_t repeated_ = 0;
  std::int64_t plant_ns_ = 0;
  std::vector<msg::TaskGoal> planned_;  // seq and stamp_ns zeroed: what makes a goal the same
};

}  // namespace amsys::runtime
