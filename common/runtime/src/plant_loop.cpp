#include "amsys/runtime/plant_loop.hpp"

#include <thread>

#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/refusals.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/system.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

using namespace std::chrono_literals;

PlantLoop::PlantLoop(PlantNode& node, PlantPort port, PlantLoopOptions options)
    : node_(node), port_(std::move(port)), options_(options) {}

void PlantLoop::on_command(const msg::ActuatorCommand& c, std::int64_t receive_ns) {
  std::lock_guard lock(mutex_);
  if (options_.lockstep && !started_) {
    ++counts_.stale_commands;  // no measurement is out yet: it answers none of this run
    return;
  }
  using Verdict = PlantNode::CommandVerdict;
  switch (node_.on_command(c, options_.lockstep)) {
    case Verdict::stale:
      if (options_.lockstep) {
        ++counts_.stale_commands;  // an answer to an earlier measurement, re-sent
      } else {
        stale_commands_.refuse(
            "answering measurement {} (stamp {} ns), older than the last applied",
            c.measurement_seq, c.stamp_ns);
      }
      return;
    case Verdict::duplicate:
      duplicate_commands_.refuse("a second answer to measurement {}", c.measurement_seq);
      return;
    case Verdict::from_future:
      future_commands_.refuse(
          "answering measurement {} stamped {} ns, ahead of the plant's measurement {} at {} ns",
          c.measurement_seq, c.stamp_ns, node_.last().seq, node_.plant().time_ns());
      return;
    case Verdict::invalid:
      invalid_commands_.refuse("answering measurement {}: NaN, Inf or outside the physical limits",
                               c.measurement_seq);
      return;
    case Verdict::accepted:
      break;
  }
  // Late: the plant has published a newer measurement since (realtime), so the period this
  // command answered went without it.
  latency_.on_command(c, receive_ns, c.measurement_seq < node_.last().seq);
  if (!options_.lockstep || lockstep_done()) return;
  // Lockstep: the answer to the measurement out there. Step and publish the next one here, in
  // the thread that brought the command, unless the plant's thread must first wait for the
  // readers' acknowledgments.
  step_and_publish(false);
  if (!lockstep_done() && counts_.steps % options_.ack_every != 0) {
    port_.publish(node_.last());
    return;  // the plant's thread sees the progress when it next looks: no wake-up per step
  }
  main_turn_ = true;
  cv_.notify_all();
}

void PlantLoop::on_fault(const msg::FaultCommand& f) {
  std::lock_guard lock(mutex_);
  if (node_.on_fault(f)) {
    ++events_received_;
    spdlog::info("fault command {}: {} {} loss {:.3f} at {} ns", f.command_id,
                 f.action == static_cast<std::uint8_t>(msg::FaultAction::inject)  ? "inject"
                 : f.action == static_cast<std::uint8_t>(msg::FaultAction::clear) ? "clear"
                                                                                  : "clear all",
                 planning::actuator_name(f.actuator), f.loss, f.at_ns);
  } else {
    spdlog::warn("refused fault command {} (unusable values)", f.command_id);
  }
  cv_.notify_all();
}

void PlantLoop::on_payload(const msg::PayloadEvent& p) {
  std::lock_guard lock(mutex_);
  const bool attach = p.action == static_cast<std::uint8_t>(msg::PayloadAction::attach);
  if (node_.on_payload(p)) {
    ++events_received_;
    spdlog::info("payload event {}: {} {:.3f} kg at {} ns", p.command_id,
                 attach ? "attach" : "release", p.mass_kg, p.at_ns);
  } else {
    spdlog::warn("refused payload event {} (unusable mass)", p.command_id);
  }
  cv_.notify_all();
}

bool PlantLoop::wait_until_ready(const std::function<bool(std::size_t)>& ready,
                                 const std::function<bool()>& stop) {
  std::unique_lock lock(mutex_);
  while (!stop()) {
    if (ready(events_received_)) return true;
    cv_.wait_for(lock, 50ms);
  }
  return false;
}

void PlantLoop::publish_state() {
  std::lock_guard lock(mutex_);
  publish_state_locked();
}

void PlantLoop::publish_state_locked() {
  port_.publish_state(node_.fault_state(state_seq_++));
}

void PlantLoop::step_and_publish(bool use_failsafe) {
  node_.step(node_.plant().time(), use_failsafe);
  ++counts_.steps;
  latency_.end_period();
  const std::int64_t t_ns = node_.last().stamp_ns;
  if (node_.state_changed() || t_ns - last_state_ns_ >= 100'000'000) {
    publish_state_locked();
    last_state_ns_ = t_ns;
  }
}

void PlantLoop::run(const std::function<bool()>& stop) {
  if (options_.lockstep) {
    run_lockstep(stop);
  } else {
    run_realtime(stop);
  }
}

void PlantLoop::run_lockstep(const std::function<bool()>& stop) {
  std::unique_lock lock(mutex_);
  const std::int64_t start_ns = util::monotonic_ns();
  started_ = true;
  port_.publish(node_.last());
  std::uint64_t seen = counts_.steps;
  const auto give_up_tries = std::max<std::int64_t>(1, options_.give_up / options_.resend_after);
  std::int64_t tries = 0;
  while (!lockstep_done() && !stop()) {
    if (main_turn_) {
      // Pace the loop to its slowest reliable reader (the recorder), so that the histories never
      // drop a sample a reader has not got yet. Not under the lock: the vendor's thread that takes
      // the acknowledgments may also deliver the commands.
      main_turn_ = false;
      lock.unlock();
      const std::int64_t t0 = util::monotonic_ns();
      const bool acked = port_.wait_for_acks(options_.ack_timeout);
      lock.lock();
      counts_.ack_wait_ns += util::monotonic_ns() - t0;
      if (!acked && worth_logging(++counts_.ack_timeouts)) {
        spdlog::warn("lockstep: a reader did not acknowledge within {} s (times so far: {})",
                     options_.ack_timeout.count(), counts_.ack_timeouts);
      }
      port_.publish(node_.last());
      seen = counts_.steps;
      tries = 0;
      continue;
    }
    cv_.wait_for(lock, options_.resend_after,
                 [&] { return main_turn_ || counts_.steps != seen || lockstep_done(); });
    if (counts_.steps != seen) {
      seen = counts_.steps;
      tries = 0;
      continue;
    }
    if (main_turn_ || lockstep_done() || stop()) continue;
    if (++tries < give_up_tries) {
      ++counts_.resends;  // the measurement or its answer seems lost: publish it again
      port_.resend(node_.last());
      continue;
    }
    ++counts_.lockstep_misses;
    spdlog::warn(
        "lockstep: no command for measurement {} in {:.1f} s; stepping with the last valid one "
        "(misses: {})",
        node_.last().seq, 1e-3 * static_cast<double>(options_.give_up.count()),
        counts_.lockstep_misses);
    step_and_publish(false);
    if (!lockstep_done()) port_.publish(node_.last());
    seen = counts_.steps;
    tries = 0;
  }
  counts_.loop_ns = util::monotonic_ns() - start_ns;
}

void PlantLoop::run_realtime(const std::function<bool()>& stop) {
  const auto period = std::chrono::nanoseconds(util::nanoseconds(node_.plant().options().dt));
  auto next = std::chrono::steady_clock::now();
  const std::int64_t start_ns = util::monotonic_ns();
  while ((options_.steps == 0 || counts_.steps < options_.steps) && !stop()) {
    std::this_thread::sleep_until(next);
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (now > next) {
      // Woken more than a period late (a preemption): no catch-up burst, which would hand the
      // loop several measurements at once; plant time falls behind the wall clock.
      ++counts_.overruns;
      next = now;
    }
    std::lock_guard lock(mutex_);
    step_and_publish(true);
    port_.publish(node_.last());
    const std::string line = failsafe_log_.after_step(node_, node_.last().t);
    if (!line.empty()) spdlog::warn("{}", line);
  }
  counts_.loop_ns = util::monotonic_ns() - start_ns;
}

std::string PlantLoop::summary() const {
  std::lock_guard lock(mutex_);
  const PlantLoopCounts& n = counts_;
  return fmt::format(
      "stopped at t={:.3f} s after {} steps in {:.3f} s of wall time ({:.1f} us per step; waiting "
      "for acknowledgments {:.3f} s): refused commands {}, missed deadlines {}, failsafe "
      "entries {}, overruns {}, lockstep misses {}, re-sent measurements {}, acknowledgment "
      "timeouts {}, commands from the future {}, stale commands {}, duplicate commands {}",
      node_.plant().time(), n.steps, 1e-9 * static_cast<double>(n.loop_ns),
      n.steps > 0 ? 1e-3 * static_cast<double>(n.loop_ns) / static_cast<double>(n.steps) : 0.0,
      1e-9 * static_cast<double>(n.ack_wait_ns), node_.refused_commands(), node_.missed_deadlines(),
      node_.failsafe_entries(), n.overruns, n.lockstep_misses, n.resends, n.ack_timeouts,
      future_commands_.count(), stale_commands_.count(), duplicate_commands_.count());
}

nlohmann::json PlantLoop::latency_json() const {
  std::lock_guard lock(mutex_);
  nlohmann::json j = latency_.to_json();
  j["holds"] = node_.missed_deadlines();
  j["overruns"] = counts_.overruns;
  return j;
}

PlantLoopCounts PlantLoop::counts() const {
  std::lock_guard lock(mutex_);
  return counts_;
}

}  // namespace amsys::runtime
