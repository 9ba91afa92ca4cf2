// amsys-plant: the simulated vehicle as a service. Publishes measurement, truth and fault state;
// applies actuator commands, faults and payload events; falls back to the failsafe when commands
// stop (docs/architecture.md, "Failsafe").
#include <condition_variable>
#include <mutex>
#include <thread>

#include "../service_io.hpp"
#include "amsys/model/kinematics.hpp"
#include "amsys/services/plant_node.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/signals.hpp"

using namespace amsys;
using namespace amsys::services;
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
};

msg::PlantFaultState fault_state(const PlantNode& node, std::uint64_t seq) {
  const model::PlantSample& y = node.last();
  msg::PlantFaultState s{};
  s.seq = seq;
  s.stamp_ns = y.stamp_ns;
  s.thrust_efficiency = y.gains.thrust_efficiency;
  s.drag_ratio_gain = y.gains.drag_ratio_gain;
  s.torque_efficiency = y.gains.torque_efficiency;
  s.payload_attached = y.payload_attached;
  s.payload_mass_kg = y.payload_attached ? node.plant().payload_mass() : 0.0;
  s.failsafe = static_cast<std::uint8_t>(node.failsafe_mode());
  s.last_command_id = node.last_command_id();
  s.refused_commands = static_cast<std::uint32_t>(node.refused_commands());
  s.missed_deadlines = static_cast<std::uint32_t>(node.missed_deadlines());
  s.clip_count = static_cast<std::uint32_t>(node.clip_count());
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The simulated aerial manipulator as a DDS service.", "amsys-plant"};
  ServiceOptions o;
  add_service_options(app, o, true, true, false);
  PlantFlags f;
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
  app.add_option("--duration", f.duration_s,
                 "stop after this plant time, s (default: the scenario's; 0 without one: run "
                 "until SIGINT/SIGTERM)");

  return util::run_main(app, argc, argv, o.common, [&]() -> int {
    util::install_shutdown_handlers();
    const model::VehicleParams vehicle = load_vehicle(o, argv[0]);
    const auto scenario = load_scenario_if_given(o);
    if (f.substeps < 1) throw UsageError("--substeps must be at least 1");
    if (f.grace_ms < 0) throw UsageError("--grace-ms must not be negative");
    double rate = scenario ? scenario->control_rate_hz : f.rate_hz;
    if (!(rate > 0 && rate <= 20000)) throw UsageError("--rate must be in (0, 20000] Hz");
    const double dt = 1.0 / rate;
    // As amsys-sim builds its plant, so that lockstep runs reproduce it.
    model::PlantOptions po;
    po.dt = dt;
    po.substeps = f.substeps;
    po.seed = f.seed.value_or(scenario ? scenario->seed : 1);
    po.noise = !f.no_noise && (!scenario || scenario->noise.enabled);
    if (scenario) {
      po.noise_mean = model::Vec8::Constant(scenario->noise.mean);
      po.noise_std = model::Vec8::Constant(scenario->noise.stddev);
      const auto& z = scenario->initial_zeta;
      po.q0 << z[0], z[1], z[2], z[3], 0.0, 0.0, z[4], z[5];
    }
    FailsafeOptions fo;
    fo.command_deadline_s = transport::kControlDeadlinePeriods * dt;
    fo.grace_s = f.grace_ms * 1e-3;
    const double duration = f.duration_s > 0 ? f.duration_s : (scenario ? scenario->duration_s : 0);
    const std::uint64_t steps =
        duration > 0 ? static_cast<std::uint64_t>(std::llround(duration / dt)) : 0;
    std::size_t expected_events = 0;
    if (scenario) expected_events = scenario->events.size();

    PlantNode node(vehicle, po, fo);
    std::mutex m;
    std::condition_variable cv;
    std::size_t events_received = 0;
    std::uint64_t answered_seq = ~0ULL;
    std::uint64_t deadline_events = 0;
    RefusalCounter foreign("command answering no measurement of this plant");

    auto participant = make_participant(o, "amsys-plant", dt);
    auto meas_writer = participant->writer<msg::Measurement>(transport::TopicId::measurement);
    auto truth_writer = participant->writer<msg::Truth>(transport::TopicId::truth);
    auto state_writer =
        participant->writer<msg::PlantFaultState>(transport::TopicId::plant_fault_state);
    const bool lockstep = o.lockstep();
    auto cmd_reader = participant->reader<msg::ActuatorCommand>(
        transport::TopicId::actuator_command,
        {.on_data =
             [&](const msg::ActuatorCommand& c) {
               std::lock_guard lock(m);
               if (lockstep && c.measurement_seq != node.last().seq) return;  // stale answer
               if (!lockstep && c.stamp_ns > node.plant().time_ns()) {
                 // Stamped ahead of this plant's time: it answers no measurement of this plant
                 // (a controller still answering a previous plant run). Taking it would make
                 // the command look fresh until plant time caught up with it.
                 foreign.refuse("stamp {} ns is ahead of plant time {} ns", c.stamp_ns,
                                node.plant().time_ns());
                 return;
               }
               // The plant owns time (DESIGN.md): a command is as old as the measurement it
               // answers, in plant time. A stall of this process then does not pass for a
               // late controller: while the plant stands still, no measurement goes unanswered.
               const double now = lockstep ? node.plant().time() : plant_seconds(c.stamp_ns);
               if (!node.on_command(to_vector<6>(c.u), now)) {
                 spdlog::warn(
                     "refused command answering measurement {}: NaN, Inf or outside "
                     "the physical limits (refused so far: {})",
                     c.measurement_seq, node.refused_commands());
                 return;
               }
               answered_seq = c.measurement_seq;
               cv.notify_all();
             },
         .events = {.on_deadline_missed =
                        [&](std::uint64_t total) {
                          std::lock_guard lock(m);
                          deadline_events = total;
                        },
                    .on_liveliness_changed = {},
                    .on_matched = {}}});
    auto fault_reader = participant->reader<msg::FaultCommand>(
        transport::TopicId::fault_command, {.on_data = [&](const msg::FaultCommand& c) {
          std::lock_guard lock(m);
          ScheduledFault sf{c.command_id,      c.action, c.actuator, c.loss,
                            c.drag_ratio_gain, c.at_ns,  c.ramp_ns,  c.duration_ns};
          if (node.on_fault(sf)) {
            ++events_received;
            spdlog::info("fault command {}: action {} actuator {} loss {:.3f} at {} ns",
                         c.command_id, c.action, c.actuator, c.loss, c.at_ns);
          } else {
            spdlog::warn("refused fault command {} (unusable values)", c.command_id);
          }
          cv.notify_all();
        }});
    auto payload_reader = participant->reader<msg::PayloadEvent>(
        transport::TopicId::payload_event, {.on_data = [&](const msg::PayloadEvent& p) {
          std::lock_guard lock(m);
          ScheduledPayload sp{p.command_id, p.action == 0, p.mass_kg, p.at_ns};
          if (node.on_payload(sp)) {
            ++events_received;
            spdlog::info("payload event {}: {} {:.3f} kg at {} ns", p.command_id,
                         p.action == 0 ? "attach" : "release", p.mass_kg, p.at_ns);
          } else {
            spdlog::warn("refused payload event {} (unusable mass)", p.command_id);
          }
          cv.notify_all();
        }});

    std::uint64_t state_seq = 0;
    auto publish = [&](const model::PlantSample& y) {
      msg::Measurement meas{y.seq, y.stamp_ns, to_array<8>(y.q_measured)};
      meas_writer->write(meas);
      msg::Truth t{};
      t.seq = y.seq;
      t.stamp_ns = y.stamp_ns;
      t.q = to_array<8>(y.q_true);
      t.qd = to_array<8>(y.qd_true);
      const model::Pose ee = model::end_effector_pose(vehicle, y.q_true);
      t.ee_position = to_array<3>(ee.position);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          t.ee_rotation[static_cast<std::size_t>(3 * r + c)] = ee.rotation(r, c);
      t.u_applied = to_array<6>(y.u_clipped);
      truth_writer->write(t);
    };
    auto publish_state = [&] { state_writer->write(fault_state(node, state_seq++)); };

    spdlog::info("{} mode, {:.0f} Hz, {} steps{}, noise {}, seed {}", o.mode, rate, steps,
                 steps == 0 ? " (until stopped)" : "", po.noise ? "on" : "off", po.seed);
    publish_state();
    if (lockstep) {
      // Start barrier: a loop to answer, and the scenario's whole schedule in hand, so that the
      // run does not depend on discovery timing.
      std::unique_lock lock(m);
      while (!util::shutdown_requested()) {
        const bool ready = meas_writer->matched_count() > 0 && cmd_reader->matched_count() > 0 &&
                           truth_writer->matched_count() >= f.truth_readers &&
                           events_received >= expected_events;
        if (ready) break;
        cv.wait_for(lock, 50ms);
      }
      spdlog::info("lockstep: loop matched, {} truth readers, {} scheduled events received",
                   truth_writer->matched_count(), events_received);
    }

    const auto period = std::chrono::nanoseconds(nanoseconds(dt));
    auto next = std::chrono::steady_clock::now();
    std::int64_t last_state_ns = 0;
    std::uint64_t overruns = 0, lockstep_misses = 0, ack_timeouts = 0;
    constexpr std::uint64_t kAckEvery = transport::kLockstepAckEvery;
    constexpr auto kAckTimeout = std::chrono::seconds(5);
    FailsafeMode last_mode = FailsafeMode::normal;
    bool hold_logged = false;
    for (std::uint64_t k = 0; (steps == 0 || k < steps) && !util::shutdown_requested(); ++k) {
      if (lockstep) {
        // Pace the loop to its slowest reliable reader (the recorder): every kAckEvery steps,
        // wait until truth and measurements so far are acknowledged, so that the histories
        // (kLockstepHistoryDepth deep) never drop a sample a reader has not got yet. Not under
        // `m`: the vendor's thread that takes the acknowledgments also delivers the commands.
        if (k > 0 && k % kAckEvery == 0 &&
            !(truth_writer->wait_for_acks(kAckTimeout) &&
              meas_writer->wait_for_acks(kAckTimeout))) {
          ++ack_timeouts;
          if (worth_logging(ack_timeouts)) {
            spdlog::warn("lockstep: a reader did not acknowledge within {} s (times so far: {})",
                         std::chrono::duration<double>(kAckTimeout).count(), ack_timeouts);
          }
        }
        std::unique_lock lock(m);
        const model::PlantSample y = node.last();
        publish(y);
        // Wait for the answer to this measurement; re-send it if it seems lost.
        int tries = 0;
        while (answered_seq != y.seq && !util::shutdown_requested()) {
          if (cv.wait_for(lock, 200ms, [&] { return answered_seq == y.seq; })) break;
          if (++tries >= 50) {
            ++lockstep_misses;
            spdlog::warn(
                "lockstep: no command for measurement {} in 10 s; stepping with the last "
                "valid one (misses: {})",
                y.seq, lockstep_misses);
            break;
          }
          publish(y);
        }
        node.step(node.plant().time(), false);
      } else {
        std::this_thread::sleep_until(next);
        next += period;
        const auto now = std::chrono::steady_clock::now();
        if (now > next) {
          // Woken more than a period late (a preemption): no catch-up burst, which would hand
          // the loop several measurements at once; plant time falls behind the wall clock.
          ++overruns;
          next = now;
        }
        std::unique_lock lock(m);
        const model::PlantSample& y = node.step(node.plant().time(), true);
        publish(y);
        if (node.failsafe_mode() != last_mode) {
          // Holds bridged within the grace are routine on a preempted machine: the first and
          // every 100th are logged (all are counted and published); safe descents always.
          const FailsafeMode mode = node.failsafe_mode();
          const std::uint64_t holds = node.missed_deadlines();
          if (mode == FailsafeMode::holding) {
            hold_logged = worth_logging(holds);
            if (hold_logged) {
              spdlog::warn(
                  "command deadline missed at t={:.3f} s: holding the last valid command (holds "
                  "so far: {})",
                  y.t, holds);
            }
          } else if (mode == FailsafeMode::safe_descent) {
            spdlog::warn("no valid command for {:.0f} ms at t={:.3f} s: failsafe safe descent",
                         1e3 * (fo.command_deadline_s + fo.grace_s), y.t);
          } else if (last_mode == FailsafeMode::safe_descent) {
            spdlog::warn("commands are back at t={:.3f} s: leaving the safe descent", y.t);
          } else if (hold_logged) {
            spdlog::warn("commands are back at t={:.3f} s: hold ended", y.t);
          }
          last_mode = mode;
        }
      }
      std::lock_guard lock(m);
      const std::int64_t t_ns = node.last().stamp_ns;
      if (node.state_changed() || t_ns - last_state_ns >= 100'000'000) {
        publish_state();
        last_state_ns = t_ns;
      }
    }
    {
      std::lock_guard lock(m);
      publish_state();
      spdlog::info(
          "stopped at t={:.3f} s: refused commands {}, missed deadlines {}, failsafe "
          "entries {}, deadline events {}, overruns {}, lockstep misses {}, acknowledgment "
          "timeouts {}, commands from the future {}",
          node.plant().time(), node.refused_commands(), node.missed_deadlines(),
          node.failsafe_entries(), deadline_events, overruns, lockstep_misses, ack_timeouts,
          foreign.count());
    }
    std::this_thread::sleep_for(200ms);  // let the last reliable samples go out
    return kExitOk;
  });
}
