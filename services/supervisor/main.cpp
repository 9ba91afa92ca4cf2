// amsys-supervisor: plays the scenario's schedule (goals, faults, payload) in plant time, watches
// every control-path deadline and every service's liveliness, publishes Health per service at
// 10 Hz, and diagnoses actuator faults for the operator (never fed back to the controller).
#include <cstring>
#include <mutex>
#include <random>
#include <thread>

#include "../service_io.hpp"
#include "amsys/services/diagnosis.hpp"
#include "amsys/services/health.hpp"
#include "amsys/services/plant_node.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::services;
using namespace std::chrono_literals;

namespace {

void publish_schedule(const planning::Scenario& sc, transport::Writer<msg::TaskGoal>& goals,
                      transport::Writer<msg::FaultCommand>& faults,
                      transport::Writer<msg::PayloadEvent>& payloads, bool with_faults,
                      bool with_payload) {
  std::uint32_t id = 1000;
  std::uint64_t seq = 0;
  for (std::size_t i = 0; i < sc.goals.size(); ++i) {
    const planning::TaskGoal& g = sc.goals[i];
    msg::TaskGoal m{};
    m.seq = seq++;
    m.goal_id = static_cast<std::uint32_t>(i + 1);
    m.start_ns = nanoseconds(g.start_s);
    m.duration_ns = nanoseconds(g.duration_s);
    m.position = to_array<3>(g.pose.position);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        m.rotation[static_cast<std::size_t>(3 * r + c)] = g.pose.rotation(r, c);
    goals.write(m);
  }
  for (const planning::ScenarioEvent& e : sc.events) {
    switch (e.type) {
      case planning::EventType::kPayloadAttach:
      case planning::EventType::kPayloadRelease: {
        if (!with_payload) break;
        msg::PayloadEvent p{};
        p.seq = seq++;
        p.command_id = ++id;
        p.action = e.type == planning::EventType::kPayloadAttach ? 0 : 1;
        p.mass_kg = e.payload_kg;
        p.at_ns = nanoseconds(e.time_s);
        payloads.write(p);
      } break;
      case planning::EventType::kFault:
      case planning::EventType::kFaultClear: {
        if (!with_faults) break;
        msg::FaultCommand f{};
        f.seq = seq++;
        f.command_id = ++id;
        f.at_ns = nanoseconds(e.time_s);
        if (e.type == planning::EventType::kFault) {
          f.action = 0;
          f.actuator = static_cast<std::uint8_t>(e.fault.actuator);
          f.loss = e.fault.loss;
          f.drag_ratio_gain = e.fault.drag_ratio_gain;
          f.ramp_ns = nanoseconds(e.fault.ramp_s);
          f.duration_ns = std::isfinite(e.fault.duration_s) ? nanoseconds(e.fault.duration_s) : 0;
        } else {
          f.action = e.clear_actuator < 0 ? 2 : 1;
          f.actuator = static_cast<std::uint8_t>(std::max(0, e.clear_actuator));
        }
        faults.write(f);
      } break;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Supervisor: scenario schedule, health of every service, fault diagnosis.",
               "amsys-supervisor"};
  ServiceOptions o;
  add_service_options(app, o, true, true, false);
  bool no_faults = false, no_payload = false;
  double start_timeout = 60.0;
  app.add_flag("--no-faults", no_faults, "do not play the scenario's faults");
  app.add_flag("--no-payload", no_payload, "do not play the scenario's payload events");
  app.add_option("--start-timeout", start_timeout, "exit 1 if no plant is seen within S seconds")
      ->capture_default_str();
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    const double period = scenario ? scenario->control_period_s() : 1e-3;
    auto participant = make_participant(o, "amsys-supervisor", period);

    std::mutex m;
    HealthOptions health_options;
    health_options.deadline_s = transport::kControlDeadlinePeriods * period;
    HealthTracker health(health_options);
    FaultDiagnoser diagnoser(vehicle);
    std::int64_t plant_ns = 0;
    model::Vec8 q_hat = model::Vec8::Zero();
    q_hat[model::kZ] = 1.0;
    model::Vec6 u = model::Vec6::Zero();
    bool payload = false;
    double payload_kg = 0.0;
    bool have_estimate = false, have_command = false;

    // The streams stop by design once the plant has reached the scenario's end: silence from
    // then on is not a missed deadline.
    const double end_s = scenario ? scenario->duration_s - 1.5 * period : 0.0;
    auto watch = [&](ServiceKind s) {
      return transport::ReaderEvents{.on_deadline_missed =
                                         [&, s](std::uint64_t) {
                                           std::lock_guard lock(m);
                                           if (scenario && seconds(plant_ns) >= end_s) return;
                                           health.on_deadline_missed(s, wall_s());
                                         },
                                     .on_liveliness_changed =
                                         [&, s](int alive, int) {
                                           std::lock_guard lock(m);
                                           health.on_liveliness(s, alive, wall_s());
                                         },
                                     .on_matched = {}};
    };
    auto meas = participant->reader<msg::Measurement>(
        transport::TopicId::measurement,
        {.events = watch(ServiceKind::plant),
         .on_data_info = [&](const msg::Measurement& x, const transport::SampleInfo& i) {
           std::lock_guard lock(m);
           health.on_sample(ServiceKind::plant, wall_s(), source_seconds(i));
           plant_ns = std::max(plant_ns, x.stamp_ns);
         }});
    auto est = participant->reader<msg::StateEstimate>(
        transport::TopicId::state_estimate,
        {.events = watch(ServiceKind::estimator),
         .on_data_info = [&](const msg::StateEstimate& x, const transport::SampleInfo& i) {
           std::lock_guard lock(m);
           health.on_sample(ServiceKind::estimator, wall_s(), source_seconds(i));
           if (!all_finite(x.q)) return;
           q_hat = to_vector<8>(x.q);
           have_estimate = true;
         }});
    auto cmd = participant->reader<msg::ActuatorCommand>(
        transport::TopicId::actuator_command,
        {.events = watch(ServiceKind::controller),
         .on_data_info = [&](const msg::ActuatorCommand& x, const transport::SampleInfo& i) {
           std::lock_guard lock(m);
           health.on_sample(ServiceKind::controller, wall_s(), source_seconds(i));
           // What the plant refuses does not act on the vehicle: not a diagnosis input.
           if (!command_valid(vehicle, to_vector<6>(x.u))) return;
           u = to_vector<6>(x.u);
           have_command = true;
         }});
    auto traj = participant->reader<msg::TrajectorySegment>(
        transport::TopicId::trajectory, {.on_data =
                                             [&](const msg::TrajectorySegment&) {
                                               std::lock_guard lock(m);
                                               health.on_sample(ServiceKind::planner, wall_s());
                                             },
                                         .events = watch(ServiceKind::planner)});
    auto plant_state = participant->reader<msg::PlantFaultState>(
        transport::TopicId::plant_fault_state, {.on_data = [&](const msg::PlantFaultState& s) {
          std::lock_guard lock(m);
          payload = s.payload_attached;
          payload_kg = s.payload_mass_kg;
        }});
    auto status = participant->reader<msg::ControllerStatus>(
        transport::TopicId::controller_status, {.on_data = [&](const msg::ControllerStatus& s) {
          std::lock_guard lock(m);
          if (!have_estimate || !have_command || !all_finite(s.tau_dis)) return;
          diagnoser.update(seconds(s.stamp_ns), q_hat, to_vector<8>(s.tau_dis), u, payload,
                           payload_kg);
        }});
    auto health_writer = participant->writer<msg::Health>(transport::TopicId::health);
    auto diag_writer =
        participant->writer<msg::FaultDiagnosis>(transport::TopicId::fault_diagnosis);
    auto goal_writer = participant->writer<msg::TaskGoal>(transport::TopicId::task_goal);
    auto fault_writer = participant->writer<msg::FaultCommand>(transport::TopicId::fault_command);
    auto payload_writer = participant->writer<msg::PayloadEvent>(transport::TopicId::payload_event);
    if (scenario) {
      publish_schedule(*scenario, *goal_writer, *fault_writer, *payload_writer, !no_faults,
                       !no_payload);
      spdlog::info("scenario '{}': {} goals and {} events scheduled in plant time", scenario->name,
                   scenario->goals.size(), scenario->events.size());
    }

    const double started = wall_s();
    std::uint64_t seq = 0;
    std::array<HealthLevel, kServiceCount> last_level{};
    last_level.fill(HealthLevel::lost);
    std::array<bool, 6> reported{};
    bool plant_seen = false;
    int exit_code = kExitOk;
    while (!util::wait_for_shutdown(100ms)) {
      std::lock_guard lock(m);
      const double now = wall_s();
      health.mark_ok(ServiceKind::supervisor, now);
      for (int i = 0; i < kServiceCount; ++i) {
        const auto s = static_cast<ServiceKind>(i);
        const ServiceHealth& h = health.evaluate(s, now);
        msg::Health out{};
        out.service_id = static_cast<std::uint8_t>(i);
        out.seq = seq;
        out.stamp_ns = plant_ns;
        out.state = static_cast<std::uint8_t>(h.level);
        out.missed_deadlines = h.missed_deadlines;
        out.liveliness_lost = h.liveliness_lost;
        std::strncpy(out.last_error.data(), h.level == HealthLevel::ok ? "" : h.last_error.c_str(),
                     out.last_error.size() - 1);
        health_writer->write(out);
        if (h.level != last_level[i]) {
          const char* level[] = {"ok", "degraded", "lost"};
          spdlog::info("{}: {}{}{}", service_name(s), level[static_cast<int>(h.level)],
                       h.level == HealthLevel::ok ? "" : " - ",
                       h.level == HealthLevel::ok ? "" : h.last_error);
          last_level[i] = h.level;
        }
      }
      const DiagnosisResult& d = diagnoser.result();
      msg::FaultDiagnosis diag{};
      diag.seq = seq;
      diag.stamp_ns = plant_ns;
      for (int j = 0; j < 6; ++j) {
        diag.faulty[j] = d.faulty[j];
        diag.estimated_loss[j] = d.estimated_loss[j];
        diag.detected_ns[j] = d.detected_t[j] < 0 ? -1 : nanoseconds(d.detected_t[j]);
        if (!d.faulty[j] && reported[j]) {
          spdlog::info("diagnosis: actuator {} back to nominal (fault withdrawn)", j);
          reported[j] = false;
        }
        if (d.faulty[j] && !reported[j]) {
          const char* names[] = {"rotor1", "rotor2", "rotor3", "rotor4", "joint1", "joint2"};
          spdlog::warn("diagnosis: {} has lost about {:.0f} % (detected at t={:.3f} s)", names[j],
                       100 * d.estimated_loss[j], d.detected_t[j]);
          reported[j] = true;
        }
      }
      diag_writer->write(diag);
      ++seq;
      plant_seen = plant_seen || last_level[0] != HealthLevel::lost;
      if (scenario && seconds(plant_ns) >= end_s) {
        spdlog::info("scenario over at plant time {:.3f} s", seconds(plant_ns));
        break;
      }
      if (!plant_seen && now - started > start_timeout) {
        spdlog::error("no plant seen within {:.0f} s", start_timeout);
        exit_code = kExitFailure;
        break;
      }
    }
    {
      std::lock_guard lock(m);
      spdlog::info(
          "stopped: missed deadlines plant {} estimator {} controller {}; deadline events taken "
          "back as this process's own delay (the writer was on time): {} {} {}",
          health.evaluate(ServiceKind::plant, wall_s()).missed_deadlines,
          health.evaluate(ServiceKind::estimator, wall_s()).missed_deadlines,
          health.evaluate(ServiceKind::controller, wall_s()).missed_deadlines,
          health.withdrawn_misses(ServiceKind::plant),
          health.withdrawn_misses(ServiceKind::estimator),
          health.withdrawn_misses(ServiceKind::controller));
    }
    std::this_thread::sleep_for(200ms);
    return exit_code;
  });
}
