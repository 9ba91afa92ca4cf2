// amsys-planner: end-effector task goals -> point-to-point IK -> quintic segments in zeta,
// published as one transient-local plan (a restarted controller gets the current plan). The
// service's behaviour is runtime::PlannerService; this file wires it to the topics.
#include <mutex>

#include "../service_io.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::runtime;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"Planner service: TaskGoal -> TrajectorySegment plan.", "amsys-planner"};
  ServiceOptions o;
  add_service_options(app, o, true, true, false);
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    PlannerService node(vehicle, scenario ? scenario->initial_zeta : default_initial_zeta());
    const double period = scenario ? scenario->control_period_s() : 1e-3;

    auto participant = make_participant(o, "amsys-planner", period);
    auto writer = participant->writer<msg::TrajectorySegment>(transport::TopicId::trajectory);
    const auto kept = static_cast<std::size_t>(
        transport::topic_qos(transport::TopicId::trajectory).history_depth);
    std::mutex m;
    auto publish = [&](const std::vector<msg::TrajectorySegment>& plan) {
      if (plan.size() > kept) {
        spdlog::warn("plan {} has {} segments, more than the topic keeps for late joiners",
                     node.plans(), plan.size());
      }
      for (const msg::TrajectorySegment& s : plan) writer->write(s);
      spdlog::info("plan {}: {} segments", node.plans(), plan.size());
    };
    auto state_reader = participant->reader<msg::PlantFaultState>(
        transport::TopicId::plant_fault_state, {.on_data = [&](const msg::PlantFaultState& s) {
          std::lock_guard lock(m);
          node.on_plant_time(s.stamp_ns);
        }});
    auto goal_reader = participant->reader<msg::TaskGoal>(
        transport::TopicId::task_goal, {.on_data = [&](const msg::TaskGoal& g) {
          std::lock_guard lock(m);
          if (node.repeated(g)) {
            spdlog::info(
                "goal {} received again (a restarted supervisor replays its schedule): planned "
                "already, not again (repeats so far: {})",
                g.goal_id, node.repeated_goals());
            return;
          }
          std::string why;
          const auto plan = node.on_goal(g, why);
          if (plan.empty()) {
            spdlog::error("goal {} refused: {} (refused so far: {})", g.goal_id, why,
                          node.refused_goals());
            // The plan in use again, with the count: the supervisor's Health says it at once.
            for (const msg::TrajectorySegment& s : node.plan_again()) writer->write(s);
            return;
          }
          const planning::TrajectorySegment& last = node.planner().trajectory().segments().back();
          spdlog::info("goal {}: start {:.3f} s, {:.3f} s long", g.goal_id, last.t0_s,
                       last.duration_s);
          publish(plan);
        }});
    {
      std::lock_guard lock(m);
      publish(node.plan());  // the hold at the start
    }
    while (!util::wait_for_shutdown(1s)) {
    }
    std::lock_guard lock(m);
    spdlog::info("stopped: {} plans, {} goals refused, {} repeated goals not planned again",
                 node.plans(), node.refused_goals(), node.repeated_goals());
    return kExitOk;
  });
}
