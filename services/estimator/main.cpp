// amsys-estimator: turns noisy measurements into the state estimate (q, q') for the controller,
// with the estimator of the controller profile (lpf or kf), fed the commands it answers.
#include <mutex>
#include <optional>
#include <thread>

#include "../service_io.hpp"
#include "amsys/services/estimator_node.hpp"
#include "amsys/services/plant_node.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::services;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"State estimator service: Measurement -> StateEstimate.", "amsys-estimator"};
  ServiceOptions o;
  add_service_options(app, o, false, true, true);
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const control::ControllerProfile profile = load_profile(o, argv[0]);
    auto design = std::make_shared<const control::ControllerDesign>(profile, vehicle);
    EstimatorNode node(design);
    const bool lockstep = o.lockstep();

    auto participant = make_participant(o, "amsys-estimator", profile.period_s);
    auto writer = participant->writer<msg::StateEstimate>(transport::TopicId::state_estimate);
    std::mutex m;
    std::optional<msg::Measurement> pending;  // lockstep: waits for the command of seq - 1
    msg::StateEstimate out{};
    std::uint64_t published = 0, duplicates = 0;
    RefusalCounter bad_measurements("measurement"), bad_commands("actuator command");

    auto process = [&](const msg::Measurement& meas) {
      const estimation::StateEstimate& est = node.on_measurement(meas.seq, to_vector<8>(meas.q));
      out.seq = published++;
      out.stamp_ns = meas.stamp_ns;
      out.measurement_seq = meas.seq;
      out.q = to_array<8>(est.q);
      out.qd = to_array<8>(est.qd);
      out.q_measured = meas.q;
      writer->write(out);
    };
    auto meas_reader = participant->reader<msg::Measurement>(
        transport::TopicId::measurement, {.on_data = [&](const msg::Measurement& meas) {
          std::lock_guard lock(m);
          if (!all_finite(meas.q)) {
            bad_measurements.refuse("seq {}: NaN or Inf in q", meas.seq);
            return;
          }
          if (node.started() && meas.seq <= node.last_seq()) {
            // A re-sent measurement (lockstep): answer again with the estimate already made.
            ++duplicates;
            if (meas.seq == node.last_seq()) writer->write(out);
            return;
          }
          if (lockstep && !node.ready_for(meas.seq)) {
            pending = meas;
            return;
          }
          process(meas);
        }});
    auto cmd_reader = participant->reader<msg::ActuatorCommand>(
        transport::TopicId::actuator_command, {.on_data = [&](const msg::ActuatorCommand& c) {
          std::lock_guard lock(m);
          if (!command_valid(vehicle, to_vector<6>(c.u))) {
            // The plant refuses it too: it must not feed the estimate either.
            bad_commands.refuse("answering measurement {}: NaN, Inf or outside the physical limits",
                                c.measurement_seq);
            return;
          }
          if (node.started() && c.measurement_seq == node.last_seq()) {
            node.on_command(c.measurement_seq, to_vector<6>(c.u));
          } else if (!lockstep && node.started()) {
            node.on_command(c.measurement_seq, to_vector<6>(c.u));
          }
          if (pending && node.ready_for(pending->seq)) {
            const msg::Measurement meas = *pending;
            pending.reset();
            process(meas);
          }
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
        published, duplicates, bad_measurements.count(), bad_commands.count());
    return kExitOk;
  });
}
