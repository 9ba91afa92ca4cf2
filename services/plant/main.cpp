// amsys-plant: the simulated vehicle as a service. Publishes measurement, truth and fault state;
// applies actuator commands, faults and payload events; falls back to the failsafe when commands
// stop (docs/architecture.md, "Failsafe"). The node is runtime::PlantNode, its loops
// runtime::PlantLoop; this file wires them to the topics.
#include <atomic>
#include <fstream>
#include <thread>

#include "../service_io.hpp"
#include "amsys/runtime/plant_loop.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::runtime;
using namespace std::chrono_literals;

namespace {

struct PlantFlags {
  double rate_hz = 1000.0;
  int substeps = 1;
  std::optional<std::uint64_t> seed;
  bool no_noise = false;
  double grace_ms = 20.0;
  double duration_s = 0.0;
  int truth_readers = 0;
  PlantEffectFlags effects;
  std::string latency_out;
};

void add_plant_flags(CLI::App& app, PlantFlags& f) {
  app.add_option("--rate", f.rate_hz, "control rate, Hz (the scenario's when one is given)")
      ->capture_default_str();
  app.add_option("--substeps", f.substeps, "RK4 steps per control period")->capture_default_str();
  app.add_option("--seed", f.seed, "noise seed (default: the scenario's, else 1)");
  app.add_flag("--no-noise", f.no_noise, "measurement without noise");
  app.add_option("--grace-ms", f.grace_ms,
                 "failsafe: hold the last command this long after a missed deadline")
      ->capture_default_str();
  app.add_option("--truth-readers", f.truth_readers,
                 "lockstep: before the first step, also wait until this many readers of the truth "
                 "topic are matched (the recorder), so that they miss nothing")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  app.add_option("--latency-out", f.latency_out,
                 "at the end, write the loop latency and the period counts (the `latency` entry "
                 "of metrics.json, docs/architecture.md \"Loop latency\") to this JSON file");
  app.add_option("--duration", f.duration_s,
                 "stop after this plant time, s (default: the scenario's; 0 without one: run "
                 "until SIGINT/SIGTERM)");
  add_plant_effect_flags(app, f.effects);
}

struct Readers {
  std::unique_ptr<transport::Reader<msg::ActuatorCommand>> command;
  std::unique_ptr<transport::Reader<msg::FaultCommand>> faults;
  std::unique_ptr<transport::Reader<msg::PayloadEvent>> payloads;
};

// The commands, faults and payload events, handed to the loop.
Readers subscribe(transport::Participant& p, PlantLoop& loop,
                  std::atomic<std::uint64_t>& deadline_events) {
  using transport::TopicId;
  Readers r;
  r.command = p.reader<msg::ActuatorCommand>(
      TopicId::actuator_command,
      {.on_data = [&](const msg::ActuatorCommand& c) { loop.on_command(c, util::wall_clock_ns()); },
       .events = {.on_deadline_missed = [&](std::uint64_t total) { deadline_events = total; },
                  .on_liveliness_changed = {},
                  .on_matched = {}}});
  r.faults = p.reader<msg::FaultCommand>(
      TopicId::fault_command, {.on_data = [&](const msg::FaultCommand& c) { loop.on_fault(c); }});
  r.payloads = p.reader<msg::PayloadEvent>(
      TopicId::payload_event, {.on_data = [&](const msg::PayloadEvent& e) { loop.on_payload(e); }});
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The simulated aerial manipulator as a DDS service.", "amsys-plant"};
  ServiceOptions o;
  add_service_options(app, o, true, true, false);
  PlantFlags f;
  add_plant_flags(app, f);
  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams nominal = load_vehicle(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    if (f.substeps < 1) throw UsageError("--substeps must be at least 1");
    if (f.grace_ms < 0) throw UsageError("--grace-ms must not be negative");
    if (!f.latency_out.empty() && !std::ofstream(f.latency_out)) {
      throw UsageError("--latency-out: cannot write " + f.latency_out);
    }
    const double rate = scenario ? scenario->control_rate_hz : f.rate_hz;
    if (!(rate > 0 && rate <= 20000)) throw UsageError("--rate must be in (0, 20000] Hz");
    const double dt = 1.0 / rate;
    const std::uint64_t seed = f.seed.value_or(scenario ? scenario->seed : 1);
    FailsafeOptions fo;
    fo.command_deadline_s = transport::kControlDeadlinePeriods * dt;
    fo.grace_s = f.grace_ms * 1e-3;
    const planning::Scenario* sc = scenario ? &*scenario : nullptr;
    model::PlantOptions po = plant_options(sc, rate, seed, !f.no_noise, f.substeps);
    apply_overrides(f.effects.overrides(), po);
    const model::VehicleParams truth = plant_vehicle(nominal, sc, f.effects.plant_vehicle, seed);
    PlantNode node(nominal, truth, po, fo);
    const model::VehicleParams& vehicle = node.vehicle();
    const double duration = f.duration_s > 0 ? f.duration_s : (scenario ? scenario->duration_s : 0);
    PlantLoopOptions lo;
    lo.lockstep = o.lockstep();
    lo.steps = duration > 0 ? static_cast<std::uint64_t>(std::llround(duration / dt)) : 0;
    lo.ack_every = transport::kLockstepAckEvery;

    using transport::TopicId;
    auto participant = make_participant(o, "amsys-plant", dt);
    auto meas_writer = participant->writer<msg::Measurement>(TopicId::measurement);
    auto truth_writer = participant->writer<msg::Truth>(TopicId::truth);
    auto state_writer = participant->writer<msg::PlantFaultState>(TopicId::plant_fault_state);
    PlantLoop loop(node,
                   {.publish =
                        [&](const model::PlantSample& y) {
                          write_stamped(*meas_writer, measurement_message(y));
                          truth_writer->write(truth_message(vehicle, y));
                        },
                    .resend =
                        [&](const model::PlantSample& y) {
                          write_stamped(*meas_writer, measurement_message(y));
                        },
                    .publish_state = [&](const msg::PlantFaultState& s) { state_writer->write(s); },
                    .wait_for_acks =
                        [&](std::chrono::nanoseconds timeout) {
                          return truth_writer->wait_for_acks(timeout) &&
                                 meas_writer->wait_for_acks(timeout);
                        }},
                   lo);
    std::atomic<std::uint64_t> deadline_events{0};
    const auto readers = subscribe(*participant, loop, deadline_events);
    spdlog::info("{} mode, {:.0f} Hz, {} steps{}, noise {}, seed {}", o.mode, rate, lo.steps,
                 lo.steps == 0 ? " (until stopped)" : "",
                 node.plant().options().noise ? "on" : "off", seed);
    if (const std::string e = describe_plant_effects(po, truth, nominal); !e.empty()) {
      spdlog::info("not told to the controller: {}", e);
    }
    loop.publish_state();
    const auto stop = [] { return util::shutdown_requested(); };
    if (lo.lockstep) {
      // Start barrier: a loop to answer, and the scenario's whole schedule in hand, so that the
      // run does not depend on discovery timing.
      const std::size_t expected_events = scenario ? scenario->events.size() : 0;
      const bool ready = loop.wait_until_ready(
          [&](std::size_t events) {
            return meas_writer->matched_count() > 0 && readers.command->matched_count() > 0 &&
                   truth_writer->matched_count() >= f.truth_readers && events >= expected_events;
          },
          stop);
      if (ready) {
        spdlog::info("lockstep: loop matched, {} truth readers, scheduled events received",
                     truth_writer->matched_count());
      } else {
        spdlog::warn(
            "lockstep: stopped before the start: measurement readers {}, command writers {}, truth "
            "readers {} of {}, scheduled events expected {}",
            meas_writer->matched_count(), readers.command->matched_count(),
            truth_writer->matched_count(), f.truth_readers, expected_events);
      }
    }
    loop.run(stop);
    loop.publish_state();
    spdlog::info("{}, deadline events {}", loop.summary(), deadline_events.load());
    const nlohmann::json latency = loop.latency_json();
    spdlog::info("loop latency:\n{}", latency_table(latency));
    if (!f.latency_out.empty()) {
      std::ofstream out(f.latency_out);
      out << latency.dump(1) << "\n";
      if (!out) {
        spdlog::error("cannot write {}", f.latency_out);
        return kExitFailure;
      }
    }
    std::this_thread::sleep_for(200ms);  // let the last reliable samples go out
    return kExitOk;
  });
}
