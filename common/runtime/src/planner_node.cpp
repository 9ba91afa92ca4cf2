#include "amsys/runtime/planner_node.hpp"

#include "amsys/model/kinematics.hpp"
#include "amsys/planning/kinematics.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

model::Vec8 q_of_zeta(const planning::Vec6& zeta) {
  model::Vec8 q;
  q << zeta[0], zeta[1], zeta[2], zeta[3], 0.0, 0.0, zeta[4], zeta[5];
  return q;
}

planning::ArmGeometry arm_geometry(const model::VehicleParams& params) {
  const planning::ArmGeometry arm{params.d0, params.L1, params.L2};
  // The closed form holds only for the arm topology of docs/model.md §3.2: compare with the FK.
  const double probes[3][2] = {{0.0, 0.0}, {0.4, -0.7}, {-0.9, 1.3}};
  for (const auto& pr : probes) {
    planning::Vec6 zeta;
    zeta << 0.1, -0.2, 1.0, 0.5, pr[0], pr[1];
    const model::Pose m = model::end_effector_pose(params, q_of_zeta(zeta));
    const planning::EndEffectorPose p = planning::hover_end_effector_pose(arm, zeta);
    if ((m.position - p.position).norm() > 1e-9 || (m.rotation - p.rotation).norm() > 1e-9) {
      throw ConfigError(params.source +
                        ": the arm's DH table is not the topology of the closed-form IK "
                        "(docs/model.md, \"3.2 Arm\"); the planner cannot invert it");
    }
  }
  return arm;
}

planning::Vec6 default_initial_zeta() {
  planning::Vec6 z;
  z << 0, 0, 1, 0, 0, 0;
  return z;
}

PlannerService::PlannerService(const model::VehicleParams& vehicle,
                               const planning::Vec6& initial_zeta)
    : planner_(arm_geometry(vehicle), 0.0, initial_zeta) {}

std::vector<msg::TrajectorySegment> PlannerService::plan() {
  ++plan_id_;
  return plan_again();
}

std::vector<msg::TrajectorySegment> PlannerService::plan_again() {
  if (plan_id_ == 0) return {};
  std::vector<msg::TrajectorySegment> out =
      plan_messages(planner_.trajectory(), plan_id_, seq_, plant_ns_);
  for (msg::TrajectorySegment& s : out) s.refused_goals = static_cast<std::uint32_t>(refused_);
  return out;
}

namespace {

msg::TaskGoal goal_identity(msg::TaskGoal g) {
  g.seq = 0;
  g.stamp_ns = 0;
  return g;
}

bool same_goal(const msg::TaskGoal& a, const msg::TaskGoal& b) {
  return a.goal_id == b.goal_id && a.start_ns == b.start_ns && a.duration_ns == b.duration_ns &&
         a.position == b.position && a.rotation == b.rotation;
}

}  // namespace

bool PlannerService::repeated(const msg::TaskGoal& g) {
  // A goal "now" (start_ns < 0) is new each time it is sent.
  if (g.start_ns < 0) return false;
  const msg::TaskGoal id = goal_identity(g);
  for (const msg::TaskGoal& p : planned_) {
    if (same_goal(p, id)) {
      ++repeated_;
      return true;
    }
  }
  return false;
}

std::vector<msg::TrajectorySegment> PlannerService::on_goal(const msg::TaskGoal& g,
                                                            std::string& why) {
  const planning::TaskGoal goal = goal_from_message(g, util::seconds(plant_ns_));
  try {
    planner_.plan(goal);
  } catch (const std::exception& e) {
    ++refused_;
    why = e.what();
    return {};
  }
  if (g.start_ns >= 0) planned_.push_back(goal_identity(g));
  return plan();
}

}  // namespace amsys::runtime
