#include "amsys/runtime/supervisor_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string_view>
#include <utility>

#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/time.hpp"

namespace amsys::runtime {

SupervisorNode::SupervisorNode(const model::VehicleParams& vehicle, const HealthOptions& health,
                               double end_s)
    : vehicle_(vehicle), health_(health), diagnoser_(vehicle), end_s_(end_s) {
  q_hat_[model::kZ] = 1.0;
  last_level_.fill(msg::HealthState::lost);
}

std::string SupervisorNode::summary(double now_s) {
  using msg::ServiceId;
  HealthTracker& h = health_;
  return fmt::format(
      "stopped: missed deadlines plant {} estimator {} controller {}; deadline events taken "
      "back as this process's own delay (the writer was on time): {} {} {}",
      h.evaluate(ServiceId::plant, now_s).missed_deadlines,
      h.evaluate(ServiceId::estimator, now_s).missed_deadlines,
      h.evaluate(ServiceId::controller, now_s).missed_deadlines,
      h.withdrawn_misses(ServiceId::plant), h.withdrawn_misses(ServiceId::estimator),
      h.withdrawn_misses(ServiceId::controller));
}

double SupervisorNode::plant_time_s() const {
  return util::seconds(plant_ns_);
}

void SupervisorNode::on_measurement(const msg::Measurement& m, double now_s, double source_s) {
  health_.on_sample(msg::ServiceId::plant, now_s, source_s);
  plant_ns_ = std::max(plant_ns_, m.stamp_ns);
  if (plant_silent_since_ >= 0 && last_measurement_s_ >= 0) {
    plant_gap_s_ = std::max(plant_gap_s_, now_s - last_measurement_s_);
  }
  last_measurement_s_ = now_s;
}

void SupervisorNode::on_estimate(const msg::StateEstimate& e, double now_s, double source_s) {
  health_.on_sample(msg::ServiceId::estimator, now_s, source_s);
  note_refused(msg::ServiceId::estimator, e.refused_inputs);
  if (!all_finite(e.q)) return;
  q_hat_ = to_vector<8>(e.q);
  have_estimate_ = true;
}

void SupervisorNode::on_command(const msg::ActuatorCommand& c, double now_s, double source_s) {
  health_.on_sample(msg::ServiceId::controller, now_s, source_s);
  note_refused(msg::ServiceId::controller, c.refused_inputs);
  // What the plant refuses does not act on the vehicle: not a diagnosis input.
  if (!command_valid(vehicle_, to_vector<6>(c.u))) return;
  u_ = to_vector<6>(c.u);
  have_command_ = true;
}

void SupervisorNode::on_segment(const msg::TrajectorySegment& s, double now_s) {
  health_.on_sample(msg::ServiceId::planner, now_s);
  note_refused(msg::ServiceId::planner, s.refused_goals);
}

void SupervisorNode::on_plant_state(const msg::PlantFaultState& s) {
  payload_ = s.payload_attached;
  payload_kg_ = s.payload_mass_kg;
  failsafe_ = s.failsafe;
  failsafe_stamp_ns_ = s.stamp_ns;
  plant_missed_ = s.missed_deadlines;
  note_refused(msg::ServiceId::plant, s.refused_commands + s.stale_commands + s.refused_events);
  if (plant_silent_since_ >= 0) plant_back_pending_ = true;
}

namespace {

std::string_view failsafe_name(std::uint8_t f) {
  switch (static_cast<msg::FailsafeState>(f)) {
    case msg::FailsafeState::normal:
      return "normal";
    case msg::FailsafeState::holding:
      return "holding the last command";
    case msg::FailsafeState::safe_descent:
      return "safe descent";
  }
  return "unknown";
}

bool periodic_service(int i) {
  return i == 0 || i == 1 || i == 3;
}

}  // namespace

// Which services fell silent together, and why as far as the supervisor can tell: every service
// of another host silent at once is that host (or the link to it) gone; a silent service whose
// input is silent too waits for it. Annotates the Health samples and says it once per change.
void SupervisorNode::judge_silence(double now_s) {
  Report& r = report_;
  std::array<bool, kServiceCount> silent{};
  bool any = false;
  for (int i = 0; i < kServiceCount; ++i) {
    const msg::Health& h = r.health[static_cast<std::size_t>(i)];
    silent[static_cast<std::size_t>(i)] =
        periodic_service(i) && h.state == static_cast<std::uint8_t>(msg::HealthState::lost) &&
        std::string_view(h.last_error.data()) != "not seen yet";
    any = any || silent[static_cast<std::size_t>(i)];
  }
  // The plant's failsafe, once it is heard again after a silence.
  if (silent[0] && plant_silent_since_ < 0) {
    plant_silent_since_ = now_s;
    plant_missed_before_ = plant_missed_;
  }
  if (!silent[0] && plant_silent_since_ >= 0 && plant_back_pending_) {
    r.info.push_back(fmt::format(
        "plant heard again after {:.2f} s: failsafe {} at plant time {:.3f} s, {} missed "
        "command deadlines ({} during the silence)",
        plant_gap_s_, failsafe_name(failsafe_), util::seconds(failsafe_stamp_ns_), plant_missed_,
        plant_missed_ - plant_missed_before_));
    plant_silent_since_ = -1;
    plant_gap_s_ = 0;
    plant_back_pending_ = false;
  } else if (!silent[0] && plant_silent_since_ >= 0 && now_s - plant_silent_since_ > 5.0) {
    plant_silent_since_ = -1;  // heard again, but no fault state came: say nothing
    plant_gap_s_ = 0;
  }
  std::string text;
  std::array<std::string, kServiceCount> note{};
  const std::string& own = hosts_[static_cast<std::size_t>(msg::ServiceId::supervisor)];
  if (any) {
    std::vector<std::string> done;
    for (int i = 0; i < kServiceCount; ++i) {
      const std::string& host = hosts_[static_cast<std::size_t>(i)];
      if (!silent[static_cast<std::size_t>(i)] || host.empty() || host == own) continue;
      if (std::find(done.begin(), done.end(), host) != done.end()) continue;
      bool all = true;
      std::string names;
      for (int j = 0; j < kServiceCount; ++j) {
        if (!periodic_service(j) || hosts_[static_cast<std::size_t>(j)] != host) continue;
        all = all && silent[static_cast<std::size_t>(j)];
        names +=
            (names.empty() ? "" : ", ") + std::string(service_name(static_cast<msg::ServiceId>(j)));
      }
      if (!all) continue;
      done.push_back(host);
      text += (text.empty() ? "" : "; ") +
              fmt::format("host {} silent ({}): link or host down", host, names);
      for (int j = 0; j < kServiceCount; ++j) {
        if (hosts_[static_cast<std::size_t>(j)] == host) {
          note[static_cast<std::size_t>(j)] = "host " + host + " silent";
        }
      }
    }
    // Inputs: the estimator reads the plant's measurement, the controller the estimate.
    const std::array<std::pair<int, int>, 2> input{{{1, 0}, {3, 1}}};
    for (const auto& [svc, in] : input) {
      if (!silent[static_cast<std::size_t>(svc)] || !silent[static_cast<std::size_t>(in)] ||
          !note[static_cast<std::size_t>(svc)].empty()) {
        continue;
      }
      const std::string in_name(service_name(static_cast<msg::ServiceId>(in)));
      note[static_cast<std::size_t>(svc)] = "waits for " + in_name;
      text += (text.empty() ? "" : "; ") +
              fmt::format("{} silent, waiting for {}",
                          service_name(static_cast<msg::ServiceId>(svc)), in_name);
    }
    if (text.empty()) {
      std::string names;
      for (int i = 0; i < kServiceCount; ++i) {
        if (silent[static_cast<std::size_t>(i)]) {
          names += (names.empty() ? "" : ", ") +
                   std::string(service_name(static_cast<msg::ServiceId>(i)));
        }
      }
      text = "silent: " + names;
    }
  }
  for (int i = 0; i < kServiceCount; ++i) {
    const std::string& n = note[static_cast<std::size_t>(i)];
    if (n.empty()) continue;
    auto& field = r.health[static_cast<std::size_t>(i)].last_error;
    const std::string joined = std::string(field.data()) + "; " + n;
    std::strncpy(field.data(), joined.c_str(), field.size() - 1);
    field[field.size() - 1] = '\0';
  }
  if (text != silence_) {
    if (!text.empty()) r.warnings.push_back(text);
    if (text.empty() && !silence_.empty()) r.info.push_back("every service heard again");
    silence_ = text;
  }
}

void SupervisorNode::on_status(const msg::ControllerStatus& s) {
  if (std::isfinite(s.heading_authority)) heading_authority_ = s.heading_authority;
  if (!have_estimate_ || !have_command_ || !all_finite(s.tau_dis)) return;
  diagnoser_.update(util::seconds(s.stamp_ns), q_hat_, to_vector<8>(s.tau_dis), u_, payload_,
                    payload_kg_);
}

void SupervisorNode::note_refused(msg::ServiceId s, std::uint32_t count) {
  Refusals& r = refused_[static_cast<std::size_t>(s)];
  if (r.after_loss && count < r.run) {
    r.earlier += r.run;  // a restarted service counts from 0 again
    r.run = count;
  }
  r.after_loss = false;
  r.run = std::max<std::uint64_t>(r.run, count);
}

void SupervisorNode::on_deadline_missed(msg::ServiceId s, double now_s) {
  if (scenario_over()) return;  // the streams stop by design at the scenario's end
  health_.on_deadline_missed(s, now_s);
}

void SupervisorNode::on_liveliness(msg::ServiceId s, int alive_writers, double now_s) {
  health_.on_liveliness(s, alive_writers, now_s);
  if (alive_writers == 0) refused_[static_cast<std::size_t>(s)].after_loss = true;
}

const SupervisorNode::Report& SupervisorNode::tick(double now_s) {
  Report& r = report_;
  r.info.clear();
  r.warnings.clear();
  health_.mark_ok(msg::ServiceId::supervisor, now_s);
  for (int i = 0; i < kServiceCount; ++i) {
    const auto s = static_cast<msg::ServiceId>(i);
    const ServiceHealth& h = health_.evaluate(s, now_s);
    msg::Health& out = r.health[static_cast<std::size_t>(i)];
    out = msg::Health{};
    out.service_id = static_cast<std::uint8_t>(i);
    out.seq = seq_;
    out.stamp_ns = plant_ns_;
    // docs/control.md §9.5: the controller that has given up heading (a rotor loss past the
    // feasibility boundary) is degraded while it lasts.
    msg::HealthState level = h.level;
    std::string error = h.last_error;
    if (s == msg::ServiceId::controller && heading_authority_ < 1.0 &&
        level != msg::HealthState::lost) {
      const std::string heading =
          fmt::format("heading given up: rotors saturated (authority {:.2f})", heading_authority_);
      error = level == msg::HealthState::ok ? heading : error + "; " + heading;
      level = msg::HealthState::degraded;
    }
    out.state = static_cast<std::uint8_t>(level);
    out.missed_deadlines = h.missed_deadlines;
    out.liveliness_lost = h.liveliness_lost;
    Refusals& refused = refused_[static_cast<std::size_t>(i)];
    out.refused_samples = static_cast<std::uint32_t>(refused.total());
    if (refused.total() > refused.told && now_s >= refused.next_tell_s) {
      r.warnings.push_back(
          fmt::format("{}: refused {} input sample(s) since the last report ({} in all)",
                      service_name(s), refused.total() - refused.told, refused.total()));
      refused.told = refused.total();
      refused.next_tell_s = now_s + 1.0;
    }
    const bool ok = level == msg::HealthState::ok;
    std::strncpy(out.last_error.data(), ok ? "" : error.c_str(), out.last_error.size() - 1);
    if (level != last_level_[static_cast<std::size_t>(i)]) {
      r.info.push_back(fmt::format("{}: {}{}{}", service_name(s), health_name(level),
                                   ok ? "" : " - ", ok ? "" : error));
      last_level_[static_cast<std::size_t>(i)] = level;
    }
  }
  judge_silence(now_s);
  const DiagnosisResult& d = diagnoser_.result();
  msg::FaultDiagnosis& diag = r.diagnosis;
  diag.seq = seq_;
  diag.stamp_ns = plant_ns_;
  for (std::size_t j = 0; j < 6; ++j) {
    diag.faulty[j] = d.faulty[j];
    diag.estimated_loss[j] = d.estimated_loss[j];
    diag.detected_ns[j] = d.detected_t[j] < 0 ? -1 : util::nanoseconds(d.detected_t[j]);
    if (!d.faulty[j] && reported_[j]) {
      r.info.push_back(fmt::format("diagnosis: {} back to nominal (fault withdrawn)",
                                   planning::actuator_name(static_cast<int>(j))));
      reported_[j] = false;
    }
    if (d.faulty[j] && !reported_[j]) {
      r.warnings.push_back(
          fmt::format("diagnosis: {} has lost about {:.0f} % (detected at t={:.3f} s)",
                      planning::actuator_name(static_cast<int>(j)), 100 * d.estimated_loss[j],
                      d.detected_t[j]));
      reported_[j] = true;
    }
  }
  ++seq_;
  plant_seen_ = plant_seen_ || last_level_[0] != msg::HealthState::lost;
  return r;
}

}  // namespace amsys::runtime
