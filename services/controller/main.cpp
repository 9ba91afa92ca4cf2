// amsys-controller: DOb inner loop + constrained Laguerre MPC outer loop + allocation, event
// driven on the state estimate; the reference comes from the planner's trajectory segments. The
// service's behaviour is runtime::ControllerService; this file wires it to the topics.
#include <mutex>

#include "../service_io.hpp"
#include "amsys/runtime/controller_node.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::runtime;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"Controller service: StateEstimate + trajectory -> ActuatorCommand.",
               "amsys-controller"};
  ServiceOptions o;
  add_service_options(app, o, true, true, true);
  int status_every = 1;
  app.add_option("--status-every", status_every, "publish the controller status every N steps")
      ->capture_default_str();
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    if (status_every < 1) throw UsageError("--status-every must be at least 1");
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const control::ControllerProfile profile = load_profile(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    // Lockstep: answer only once the plan holds every goal of the scenario, so that the run does
    // not depend on timing.
    const std::uint32_t plans_needed =
        o.lockstep() && scenario ? 1 + static_cast<std::uint32_t>(scenario->goals.size()) : 1;
    ControllerService node(std::make_shared<const control::ControllerDesign>(profile, vehicle),
                           plans_needed, status_every);

    auto participant = make_participant(o, "amsys-controller", profile.period_s);
    auto cmd_writer =
        participant->writer<msg::ActuatorCommand>(transport::TopicId::actuator_command);
    auto status_writer =
        participant->writer<msg::ControllerStatus>(transport::TopicId::controller_status);
    std::mutex m;
    auto traj_reader = participant->reader<msg::TrajectorySegment>(
        transport::TopicId::trajectory, {.on_data = [&](const msg::TrajectorySegment& s) {
          std::lock_guard lock(m);
          const std::uint64_t dropped = node.plan().plans_dropped();
          if (node.on_segment(s)) {
            spdlog::info("plan {} in use: {} segments", s.plan_id, s.segment_count);
          } else if (node.plan().plans_dropped() > dropped) {
            spdlog::warn(
                "refused plan {}: a segment with a non-finite value or a negative duration; the "
                "plan in use stays (refused so far: {})",
                s.plan_id, node.plan().plans_dropped());
          }
        }});
    auto est_reader = participant->reader<msg::StateEstimate>(
        transport::TopicId::state_estimate, {.on_data = [&](const msg::StateEstimate& e) {
          const std::int64_t receive_ns = util::wall_clock_ns();
          std::lock_guard lock(m);
          const ControllerService::Answer a = node.on_estimate(e, receive_ns);
          if (a.command) write_stamped(*cmd_writer, *a.command);
          if (a.status) status_writer->write(*a.status);
        }});
    spdlog::info("{} mode, profile '{}'{}", o.mode, profile.name,
                 plans_needed > 1 ? ", waiting for the whole plan" : "");
    while (!util::wait_for_shutdown(1s)) {
    }
    std::lock_guard lock(m);
    spdlog::info(
        "stopped: {} steps, {} estimates before the plan, {} estimates refused, last-guard clips "
        "{}",
        node.steps(), node.skipped_before_plan(), node.refused_estimates(),
        node.output().clip_count);
    return kExitOk;
  });
}
