// amsys-supervisor: plays the scenario's schedule (goals, faults, payload) in plant time, watches
// every control-path deadline and every service's liveliness, publishes Health per service at
// 10 Hz, and diagnoses actuator faults for the operator (never fed back to the controller). The
// service's behaviour is runtime::SupervisorNode; this file wires it to the topics.
#include <array>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "../service_io.hpp"
#include "amsys/runtime/supervisor_node.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::runtime;
using namespace std::chrono_literals;

namespace {

struct Writers {
  std::unique_ptr<transport::Writer<msg::Health>> health;
  std::unique_ptr<transport::Writer<msg::FaultDiagnosis>> diagnosis;
  std::unique_ptr<transport::Writer<msg::TaskGoal>> goals;
  std::unique_ptr<transport::Writer<msg::FaultCommand>> faults;
  std::unique_ptr<transport::Writer<msg::PayloadEvent>> payloads;
};

// The readers, kept alive for the service's life.
using Readers = std::vector<std::shared_ptr<void>>;

Writers advertise(transport::Participant& p) {
  using transport::TopicId;
  return {p.writer<msg::Health>(TopicId::health),
          p.writer<msg::FaultDiagnosis>(TopicId::fault_diagnosis),
          p.writer<msg::TaskGoal>(TopicId::task_goal),
          p.writer<msg::FaultCommand>(TopicId::fault_command),
          p.writer<msg::PayloadEvent>(TopicId::payload_event)};
}

// Every topic the supervisor watches, each sample and event handed to the node under `m`.
Readers subscribe(transport::Participant& p, SupervisorNode& node, std::mutex& m) {
  auto watch = [&](msg::ServiceId s) {
    return transport::ReaderEvents{.on_deadline_missed =
                                       [&, s](std::uint64_t) {
                                         std::lock_guard lock(m);
                                         node.on_deadline_missed(s, wall_s());
                                       },
                                   .on_liveliness_changed =
                                       [&, s](int alive, int) {
                                         std::lock_guard lock(m);
                                         node.on_liveliness(s, alive, wall_s());
                                       },
                                   .on_matched = {}};
  };
  // A control-path sample with its writer's clock: node.on_X(sample, now, source).
  auto take = [&](auto on) {
    return [&, on](const auto& x, const transport::SampleInfo& i) {
      std::lock_guard lock(m);
      (node.*on)(x, wall_s(), source_seconds(i));
    };
  };
  // Any other sample: node.on_X(sample).
  auto hand = [&](auto on) {
    return [&, on](const auto& x) {
      std::lock_guard lock(m);
      (node.*on)(x);
    };
  };
  using msg::ServiceId;
  using transport::TopicId;
  Readers r;
  r.emplace_back(p.reader<msg::Measurement>(
      TopicId::measurement,
      {.events = watch(ServiceId::plant), .on_data_info = take(&SupervisorNode::on_measurement)}));
  r.emplace_back(p.reader<msg::StateEstimate>(
      TopicId::state_estimate,
      {.events = watch(ServiceId::estimator), .on_data_info = take(&SupervisorNode::on_estimate)}));
  r.emplace_back(p.reader<msg::ActuatorCommand>(
      TopicId::actuator_command,
      {.events = watch(ServiceId::controller), .on_data_info = take(&SupervisorNode::on_command)}));
  r.emplace_back(p.reader<msg::TrajectorySegment>(TopicId::trajectory,
                                                  {.on_data =
                                                       [&](const msg::TrajectorySegment& s) {
                                                         std::lock_guard lock(m);
                                                         node.on_segment(s, wall_s());
                                                       },
                                                   .events = watch(ServiceId::planner)}));
  r.emplace_back(p.reader<msg::PlantFaultState>(
      TopicId::plant_fault_state, {.on_data = hand(&SupervisorNode::on_plant_state)}));
  r.emplace_back(p.reader<msg::ControllerStatus>(TopicId::controller_status,
                                                 {.on_data = hand(&SupervisorNode::on_status)}));
  return r;
}

void publish(Writers& w, const SupervisorNode::Report& r) {
  for (const msg::Health& h : r.health) w.health->write(h);
  w.diagnosis->write(r.diagnosis);
  for (const std::string& line : r.info) spdlog::info("{}", line);
  for (const std::string& line : r.warnings) spdlog::warn("{}", line);
}

// The 10 Hz loop until the scenario is over, SIGINT/SIGTERM, or no plant within the timeout.
int supervise(SupervisorNode& node, Writers& w, std::mutex& m, bool scenario,
              double start_timeout) {
  const double started = wall_s();
  while (!util::wait_for_shutdown(100ms)) {
    std::lock_guard lock(m);
    const double now = wall_s();
    publish(w, node.tick(now));
    if (scenario && node.scenario_over()) {
      spdlog::info("scenario over at plant time {:.3f} s", node.plant_time_s());
      return kExitOk;
    }
    if (!node.plant_seen() && now - started > start_timeout) {
      spdlog::error("no plant seen within {:.0f} s", start_timeout);
      return kExitFailure;
    }
  }
  return kExitOk;
}

// "plant=vehicle,estimator=vehicle,...": the host of each service, by ServiceId.
std::array<std::string, kServiceCount> parse_service_hosts(const std::string& text) {
  std::array<std::string, kServiceCount> hosts{};
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    bool known = false;
    for (int i = 0; i < kServiceCount && eq != std::string::npos; ++i) {
      if (item.substr(0, eq) == service_name(static_cast<msg::ServiceId>(i))) {
        hosts[static_cast<std::size_t>(i)] = item.substr(eq + 1);
        known = true;
      }
    }
    if (!known) throw UsageError("--service-hosts: '" + item + "' is not SERVICE=HOST");
  }
  return hosts;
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
  std::string service_hosts;
  app.add_option("--service-hosts", service_hosts,
                 "where each service runs, NAME=HOST,... (deploy/launch.sh gives it): services "
                 "silent together with their whole host are reported as that host silent");
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    const double period = scenario ? scenario->control_period_s() : 1e-3;
    auto participant = make_participant(o, "amsys-supervisor", period);

    std::mutex m;
    HealthOptions health_options;
    health_options.deadline_s = transport::kControlDeadlinePeriods * period;
    // The streams stop by design once the plant has reached the scenario's end.
    SupervisorNode node(vehicle, health_options,
                        scenario ? scenario->duration_s - 1.5 * period : 0);
    node.set_hosts(parse_service_hosts(service_hosts));
    const Readers readers = subscribe(*participant, node, m);
    Writers w = advertise(*participant);
    if (scenario) {
      const Schedule s = scenario_schedule(*scenario, !no_faults, !no_payload);
      for (const auto& g : s.goals) w.goals->write(g);
      for (const auto& f : s.faults) w.faults->write(f);
      for (const auto& p : s.payloads) w.payloads->write(p);
      spdlog::info("scenario '{}': {} goals and {} events scheduled in plant time", scenario->name,
                   scenario->goals.size(), scenario->events.size());
    }
    const int exit_code = supervise(node, w, m, scenario.has_value(), start_timeout);
    {
      std::lock_guard lock(m);
      spdlog::info("{}", node.summary(wall_s()));
    }
    std::this_thread::sleep_for(200ms);
    return exit_code;
  });
}
