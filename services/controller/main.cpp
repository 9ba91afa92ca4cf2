// amsys-controller: DOb inner loop + constrained Laguerre MPC outer loop + allocation, event
// driven on the state estimate; the reference comes from the planner's trajectory segments.
#include <map>
#include <mutex>
#include <thread>

#include "../service_io.hpp"
#include "amsys/control/controller.hpp"
#include "amsys/planning/trajectory.hpp"
#include "amsys/transport/trajectory_message.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::services;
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
    control::Controller controller(profile, vehicle);
    // Lockstep: answer only once the plan holds every goal of the scenario (the planner's first
    // plan is the hold at the start; one more per goal), so the run does not depend on timing.
    const std::uint32_t plan_needed =
        o.lockstep() && scenario ? 1 + static_cast<std::uint32_t>(scenario->goals.size()) : 1;

    auto participant = make_participant(o, "amsys-controller", profile.period_s);
    auto cmd_writer =
        participant->writer<msg::ActuatorCommand>(transport::TopicId::actuator_command);
    auto status_writer =
        participant->writer<msg::ControllerStatus>(transport::TopicId::controller_status);

    std::mutex m;
    planning::Trajectory trajectory;
    std::uint32_t plan_id = 0;
    std::map<std::uint32_t, std::map<std::uint32_t, msg::TrajectorySegment>> partial;
    auto traj_reader = participant->reader<msg::TrajectorySegment>(
        transport::TopicId::trajectory, {.on_data = [&](const msg::TrajectorySegment& s) {
          std::lock_guard lock(m);
          if (s.plan_id <= plan_id) return;
          auto& plan = partial[s.plan_id];
          plan[s.segment_id] = s;
          if (plan.size() < s.segment_count) return;
          planning::Trajectory t;
          for (const auto& [id, seg] : plan) t.add(transport::segment_from_message(seg));
          trajectory = std::move(t);
          plan_id = s.plan_id;
          partial.erase(partial.begin(), partial.upper_bound(plan_id));
          spdlog::info("plan {} in use: {} segments", plan_id, s.segment_count);
        }});

    msg::ActuatorCommand cmd{};
    msg::ControllerStatus status{};
    bool answered_any = false;
    std::uint64_t steps = 0, skipped = 0;
    RefusalCounter bad_estimates("state estimate");
    auto est_reader = participant->reader<msg::StateEstimate>(
        transport::TopicId::state_estimate, {.on_data = [&](const msg::StateEstimate& e) {
          std::lock_guard lock(m);
          if (!all_finite(e.q) || !all_finite(e.qd) || !all_finite(e.q_measured)) {
            bad_estimates.refuse("answering measurement {}: NaN or Inf", e.measurement_seq);
            return;
          }
          if (plan_id < plan_needed) {
            ++skipped;
            return;
          }
          if (answered_any && e.measurement_seq <= cmd.measurement_seq) {
            // A re-sent estimate (lockstep): the plant did not get our answer; send it again.
            if (e.measurement_seq == cmd.measurement_seq) cmd_writer->write(cmd);
            return;
          }
          const std::int64_t t0 = util::monotonic_ns();
          const double t = plant_seconds(e.stamp_ns);
          const control::ControllerInput in = control::make_input(
              t, e.measurement_seq, to_vector<8>(e.q_measured), trajectory.sample(t));
          estimation::StateEstimate est;
          est.q = to_vector<8>(e.q);
          est.qd = to_vector<8>(e.qd);
          const control::ControllerOutput& out = controller.step(in, est);
          cmd.seq = steps;
          cmd.stamp_ns = e.stamp_ns;
          cmd.measurement_seq = e.measurement_seq;
          cmd.u = to_array<6>(out.u);
          cmd_writer->write(cmd);
          answered_any = true;
          if (steps % static_cast<std::uint64_t>(status_every) == 0) {
            status.seq = steps;
            status.stamp_ns = e.stamp_ns;
            status.measurement_seq = e.measurement_seq;
            status.tau_dis = to_array<8>(out.tau_dis_hat);
            status.qdd_des = to_array<8>(out.qdd_des);
            status.attitude_ref = msg::F64x2{out.theta_ref, out.phi_ref};
            status.tau_des = to_array<8>(out.tau_des);
            status.u_unclipped = to_array<6>(out.u_unclipped);
            status.active_constraints = static_cast<std::uint32_t>(out.active_constraints);
            status.qp_iterations = static_cast<std::uint32_t>(out.qp_iterations);
            status.guard_clips = static_cast<std::uint32_t>(out.clip_count);
            status.solve_time_ns = util::monotonic_ns() - t0;
            status_writer->write(status);
          }
          ++steps;
        }});
    spdlog::info("{} mode, profile '{}'{}", o.mode, profile.name,
                 plan_needed > 1 ? ", waiting for the whole plan" : "");
    while (!util::wait_for_shutdown(1s)) {
    }
    std::lock_guard lock(m);
    spdlog::info(
        "stopped: {} steps, {} estimates before the plan, {} estimates refused, last-guard clips "
        "{}",
        steps, skipped, bad_estimates.count(), controller.output().clip_count);
    return kExitOk;
  });
}
