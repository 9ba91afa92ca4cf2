// amsys-planner: end-effector task goals -> point-to-point IK -> quintic segments in zeta,
// published as one transient-local plan (a restarted controller gets the current plan).
#include <mutex>
#include <thread>

#include "../service_io.hpp"
#include "amsys/planning/planner.hpp"
#include "amsys/transport/trajectory_message.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::services;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"Planner service: TaskGoal -> TrajectorySegment plan.", "amsys-planner"};
  ServiceOptions o;
  add_service_options(app, o, true, true, false);
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    const planning::ArmGeometry arm{vehicle.d0, vehicle.L1, vehicle.L2};
    planning::Vec6 initial;
    initial << 0, 0, 1, 0, 0, 0;  // hover at z = 1 m, arm hanging
    if (scenario) initial = scenario->initial_zeta;
    planning::Planner planner(arm, 0.0, initial);
    const double period = scenario ? scenario->control_period_s() : 1e-3;

    auto participant = make_participant(o, "amsys-planner", period);
    auto writer = participant->writer<msg::TrajectorySegment>(transport::TopicId::trajectory);
    std::mutex m;
    std::uint32_t plan_id = 0;
    std::uint64_t seq = 0, refused = 0;
    std::int64_t plant_ns = 0;
    auto publish_plan = [&] {
      const auto& segments = planner.trajectory().segments();
      ++plan_id;
      if (segments.size() >
          static_cast<std::size_t>(
              transport::topic_qos(transport::TopicId::trajectory).history_depth)) {
        spdlog::warn("plan {} has {} segments, more than the topic keeps for late joiners", plan_id,
                     segments.size());
      }
      for (std::size_t i = 0; i < segments.size(); ++i) {
        const planning::TrajectorySegment& s = segments[i];
        msg::TrajectorySegment out{};
        out.seq = seq++;
        out.stamp_ns = plant_ns;
        out.segment_id = static_cast<std::uint32_t>(i);
        out.segment_count = static_cast<std::uint32_t>(segments.size());
        out.plan_id = plan_id;
        transport::fill_segment(out, s);
        writer->write(out);
      }
      spdlog::info("plan {}: {} segments", plan_id, segments.size());
    };
    // Plant time, for goals that say "now" (start_ns < 0).
    auto state_reader = participant->reader<msg::PlantFaultState>(
        transport::TopicId::plant_fault_state, {.on_data = [&](const msg::PlantFaultState& s) {
          std::lock_guard lock(m);
          plant_ns = std::max(plant_ns, s.stamp_ns);
        }});
    auto goal_reader = participant->reader<msg::TaskGoal>(
        transport::TopicId::task_goal, {.on_data = [&](const msg::TaskGoal& g) {
          std::lock_guard lock(m);
          planning::TaskGoal goal;
          goal.start_s = g.start_ns < 0 ? seconds(plant_ns) + 0.5 : seconds(g.start_ns);
          goal.duration_s = seconds(g.duration_ns);
          goal.pose.position = to_vector<3>(g.position);
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
              goal.pose.rotation(r, c) = g.rotation[static_cast<std::size_t>(3 * r + c)];
          try {
            planner.plan(goal);
          } catch (const std::exception& e) {
            ++refused;
            spdlog::error("goal {} refused: {} (refused so far: {})", g.goal_id, e.what(), refused);
            return;
          }
          spdlog::info("goal {}: start {:.3f} s, {:.3f} s long", g.goal_id, goal.start_s,
                       goal.duration_s);
          publish_plan();
        }});
    {
      std::lock_guard lock(m);
      publish_plan();  // the hold at the start
    }
    while (!util::wait_for_shutdown(1s)) {
    }
    spdlog::info("stopped: {} plans, {} goals refused", plan_id, refused);
    return kExitOk;
  });
}
