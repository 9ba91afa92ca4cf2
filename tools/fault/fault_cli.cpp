#include "fault_cli.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <random>

#include "amsys/planning/scenario.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/time.hpp"

namespace amsys::fault {

namespace {

std::string quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string seconds_text(std::int64_t ns) {
  return fixed(static_cast<double>(ns) * 1e-9, 3) + " s";
}

bool is_rotor(int actuator) {
  return actuator < 4;
}

const char* efficiency_kind(int actuator) {
  return is_rotor(actuator) ? "thrust efficiency" : "torque efficiency";
}

}  // namespace

double parse_number(std::string_view text, std::string_view flag) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr != end) {
    throw UsageError(std::string(flag) + ": " + quoted(text) + " is not a number");
  }
  if (!std::isfinite(v)) {
    throw UsageError(std::string(flag) + ": " + quoted(text) + " is not a finite number");
  }
  return v;
}

std::int64_t parse_seconds_ns(std::string_view text, std::string_view flag) {
  const double s = parse_number(text, flag);
  if (s < 0.0) throw UsageError(std::string(flag) + ": must be >= 0 s, got " + std::string(text));
  if (s >= kMaxSeconds) {
    throw UsageError(std::string(flag) + ": must be below " + fixed(kMaxSeconds, 0) + " s, got " +
                     std::string(text));
  }
  return util::nanoseconds(s);
}

int parse_actuator(std::string_view name) {
  const auto index = planning::actuator_index(name);
  if (!index) {
    throw UsageError("--actuator: unknown actuator " + quoted(name) +
                     " (rotor1, rotor2, rotor3, rotor4, joint1, joint2)");
  }
  return *index;
}

double parse_timeout(std::string_view text) {
  const double t = parse_number(text, "--timeout");
  if (t <= 0.0 || t > 3600.0) {
    throw UsageError("--timeout: must be in (0, 3600] s, got " + std::string(text));
  }
  return t;
}

msg::FaultCommand build_inject(const InjectArgs& a, std::uint32_t command_id) {
  msg::FaultCommand c{};
  c.command_id = command_id;
  c.action = static_cast<std::uint8_t>(msg::FaultAction::inject);
  const int actuator = parse_actuator(a.actuator);
  c.actuator = static_cast<std::uint8_t>(actuator);
  c.loss = parse_number(a.loss, "--loss");
  if (c.loss < 0.0 || c.loss > 1.0) {
    throw UsageError("--loss: must be in [0, 1] (fraction of efficiency lost), got " + a.loss);
  }
  c.drag_ratio_gain = parse_number(a.drag_ratio_gain, "--drag-ratio-gain");
  if (!(c.drag_ratio_gain > 0.0)) {
    throw UsageError("--drag-ratio-gain: must be positive, got " + a.drag_ratio_gain);
  }
  if (!is_rotor(actuator) && c.drag_ratio_gain != 1.0) {
    throw UsageError("--drag-ratio-gain: " + a.actuator + " is a servo and has no drag ratio");
  }
  c.at_ns = a.at ? parse_seconds_ns(*a.at, "--at") : -1;
  c.ramp_ns = parse_seconds_ns(a.ramp, "--ramp");
  c.duration_ns = parse_seconds_ns(a.duration, "--duration");
  return c;
}

msg::FaultCommand build_clear(const ClearArgs& a, std::uint32_t command_id) {
  if (a.actuator.has_value() == a.all) {
    throw UsageError("clear: give exactly one of --actuator NAME or --all");
  }
  msg::FaultCommand c{};
  c.command_id = command_id;
  c.drag_ratio_gain = 1.0;
  c.at_ns = -1;
  if (a.all) {
    c.action = static_cast<std::uint8_t>(msg::FaultAction::clear_all);
  } else {
    c.action = static_cast<std::uint8_t>(msg::FaultAction::clear);
    c.actuator = static_cast<std::uint8_t>(parse_actuator(*a.actuator));
  }
  return c;
}

msg::PayloadEvent build_payload(const PayloadArgs& a, std::uint32_t command_id) {
  if (a.attach_kg.has_value() == a.release) {
    throw UsageError("payload: give exactly one of --attach KG or --release");
  }
  msg::PayloadEvent e{};
  e.command_id = command_id;
  e.at_ns = -1;
  if (a.release) {
    e.action = static_cast<std::uint8_t>(msg::PayloadAction::release);
  } else {
    e.action = static_cast<std::uint8_t>(msg::PayloadAction::attach);
    e.mass_kg = parse_number(*a.attach_kg, "--attach");
    if (!(e.mass_kg > 0.0) || e.mass_kg > kMaxPayloadKg) {
      throw UsageError("--attach: payload mass must be in (0, " + fixed(kMaxPayloadKg, 1) +
                       "] kg, got " + *a.attach_kg);
    }
  }
  return e;
}

std::uint32_t random_command_id() {
  std::random_device device;
  std::uniform_int_distribution<std::uint32_t> pick(1, UINT32_MAX);
  return pick(device);
}

double applied_efficiency(const msg::PlantFaultState& s, int actuator) {
  if (actuator >= 0 && actuator < 4) return s.thrust_efficiency[static_cast<std::size_t>(actuator)];
  if (actuator == 4 || actuator == 5) {
    return s.torque_efficiency[static_cast<std::size_t>(actuator - 4)];
  }
  return std::nan("");
}

std::string describe_confirmation(const msg::FaultCommand& c, const msg::PlantFaultState& s) {
  const int a = c.actuator;
  const std::string name = planning::actuator_name(a);
  const std::string now = " at t=" + seconds_text(s.stamp_ns);
  const auto action = static_cast<msg::FaultAction>(c.action);
  if (action == msg::FaultAction::clear_all) {
    std::string effs;
    for (int i = 0; i < 6; ++i) effs += (i ? " " : "") + fixed(applied_efficiency(s, i), 2);
    return "plant applied: all faults cleared, efficiencies rotor1..joint2 " + effs + now;
  }
  if (action == msg::FaultAction::clear) {
    return "plant applied: " + name + " cleared, " + efficiency_kind(a) + " " +
           fixed(applied_efficiency(s, a), 2) + now;
  }
  std::string details;
  if (c.drag_ratio_gain != 1.0) details += ", drag ratio gain " + fixed(c.drag_ratio_gain, 2);
  if (c.ramp_ns > 0) details += ", ramp " + seconds_text(c.ramp_ns);
  if (c.duration_ns > 0) details += ", for " + seconds_text(c.duration_ns);
  if (c.at_ns >= 0 && c.at_ns > s.stamp_ns) {
    return "scheduled: " + name + " loss " + fixed(c.loss, 2) + details +
           " at t=" + seconds_text(c.at_ns) + " (plant time now " + seconds_text(s.stamp_ns) + ")";
  }
  const double eff = applied_efficiency(s, a);
  std::string line = "plant applied: " + name + " " + efficiency_kind(a) + " " + fixed(eff, 2) +
                     " (loss " + fixed(1.0 - eff, 2) + ")" + now;
  if (std::abs((1.0 - c.loss) - eff) > 0.005) {
    line += "; commanded loss " + fixed(c.loss, 2) + details;
  } else {
    line += details.empty() ? "" : ";" + details.substr(1);
  }
  return line;
}

std::string describe_confirmation(const msg::PayloadEvent& e, const msg::PlantFaultState& s) {
  const std::string now = " at t=" + seconds_text(s.stamp_ns);
  if (static_cast<msg::PayloadAction>(e.action) == msg::PayloadAction::release) {
    return std::string("plant applied: payload released") +
           (s.payload_attached ? " (plant still reports one attached)" : "") + now;
  }
  return "plant applied: payload " +
         std::string(s.payload_attached ? "attached, " : "NOT attached, ") +
         fixed(s.payload_mass_kg, 3) + " kg" + now;
}

std::string describe_state(const msg::PlantFaultState& s) {
  std::string out = "plant fault state at t=" + seconds_text(s.stamp_ns) + " (seq " +
                    std::to_string(s.seq) + ")\n";
  for (int i = 0; i < 6; ++i) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "  %-7s %s %.3f", planning::actuator_name(i).c_str(),
                  efficiency_kind(i), applied_efficiency(s, i));
    out += buf;
    if (i < 4)
      out += "  drag ratio gain " + fixed(s.drag_ratio_gain[static_cast<std::size_t>(i)], 3);
    out += "\n";
  }
  out += "  payload: " +
         (s.payload_attached ? "attached, " + fixed(s.payload_mass_kg, 3) + " kg" : "none") + "\n";
  static const char* kFailsafe[] = {"normal", "holding last command", "safe descent"};
  out += "  failsafe: " + std::string(s.failsafe < 3 ? kFailsafe[s.failsafe] : "unknown") + " (" +
         std::to_string(s.failsafe) + ")\n";
  out += "  last command id: " + std::to_string(s.last_command_id) + "\n";
  out += "  refused commands: " + std::to_string(s.refused_commands) +
         " (stale or duplicated: " + std::to_string(s.stale_commands) + ")" +
         ", missed deadlines: " + std::to_string(s.missed_deadlines) +
         ", clips: " + std::to_string(s.clip_count) + "\n";
  return out;
}

}  // namespace amsys::fault
