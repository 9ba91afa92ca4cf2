// amsys-estimator: turns noisy measurements into the state estimate (q, q') for the controller,
// with the estimator of the controller profile (lpf or kf), fed the commands it answers. The
// service's behaviour is runtime::EstimatorService; this file wires it to the topics.
#include <mutex>

#include "../service_io.hpp"
#include "amsys/runtime/estimator_node.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::runtime;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"State estimator service: Measurement -> StateEstimate.", "amsys-estimator"};
  ServiceOptions o;
  add_service_options(app, o, false, true, true);
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const control::ControllerProfile profile = load_profile(o, argv[0]);
    EstimatorService node(std::make_shared<const control::ControllerDesign>(profile, vehicle),
                          o.lockstep());

    auto participant = make_participant(o, "amsys-estimator", profile.period_s);
    auto writer = participant->writer<msg::StateEstimate>(transport::TopicId::state_estimate);
    std::mutex m;
    auto meas_reader = participant->reader<msg::Measurement>(
        transport::TopicId::measurement, {.on_data = [&](const msg::Measurement& meas) {
          const std::int64_t receive_ns = util::wall_clock_ns();
          std::lock_guard lock(m);
          if (const msg::StateEstimate* out = node.on_measurement(meas, receive_ns)) {
            write_stamped(*writer, *out);
          }
        }});
    auto cmd_reader = participant->reader<msg::ActuatorCommand>(
        transport::TopicId::actuator_command, {.on_data = [&](const msg::ActuatorCommand& c) {
          std::lock_guard lock(m);
          if (const msg::StateEstimate* out = node.on_command(c)) write_stamped(*writer, *out);
        }});
    spdlog::info("{} mode, estimator '{}' of profile '{}'", o.mode,
                 profile.estimator.kind == estimation::EstimatorKind::kKf ? "kf" : "lpf",
                 profile.name);
    while (!util::wait_for_shutdown(1s)) {
    }
    std::lock_guard lock(m);
    spdlog::info(
        "stopped: {} estimates published, {} re-sent measurements, refused {} measurements and "
        "{} commands",
        node.published(), node.duplicates(), node.refused_measurements(), node.refused_commands());
    return kExitOk;
  });
}
