#include "amsys/planning/scenario.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

namespace amsys::planning {

namespace {

constexpr std::array<const char*, kActuatorCount> kActuatorNames = {"rotor1", "rotor2", "rotor3",
                                                                    "rotor4", "joint1", "joint2"};

std::string percent(double loss) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "-%g%%", std::round(loss * 1000.0) / 10.0);
  return buf;
}

std::vector<double> sequence_numbers(const util::ConfigNode& n) {
  const YAML::Node& raw = n.raw();
  if (!raw.IsSequence()) n.fail("", "expected a list of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    double v = 0.0;
    if (!raw[i].IsScalar() || !YAML::convert<double>::decode(raw[i], v) || !std::isfinite(v)) {
      n.fail("", "element " + std::to_string(i) + " is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

// The end-effector orientation: exactly one of a rotation matrix (rows), a unit quaternion
// [w, x, y, z] or ZYX angles [yaw, pitch, roll] (singular when x_e is vertical, as with the arm
// hanging; prefer the other two there).
Mat3 parse_rotation(const util::ConfigNode& goal) {
  const int forms =
      int(goal.has("rotation")) + int(goal.has("quaternion_wxyz")) + int(goal.has("zyx_rad"));
  if (forms != 1) {
    goal.fail("rotation", "give exactly one of rotation, quaternion_wxyz, zyx_rad");
  }
  if (goal.has("zyx_rad")) {
    const auto a = goal.fixed_numbers<3>("zyx_rad");
    return rotation_zyx(a[0], a[1], a[2]);
  }
  if (goal.has("quaternion_wxyz")) {
    const auto q = goal.fixed_numbers<4>("quaternion_wxyz");
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(n - 1.0) <= 1e-6)) {
      goal.fail("quaternion_wxyz", "norm is " + std::to_string(n) + ", expected 1");
    }
    return rotation_from_quaternion(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
  }
  const util::ConfigNode rows(goal.raw()["rotation"], goal.file(), goal.key_path("rotation"));
  const std::vector<util::ConfigNode> items = rows.items();
  if (items.size() != 3) rows.fail("", "expected 3 rows of 3 numbers");
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    const std::vector<double> v = sequence_numbers(items[i]);
    if (v.size() != 3) items[i].fail("", "expected 3 numbers");
    for (int j = 0; j < 3; ++j) r(i, j) = v[j];
  }
  const double orth = (r.transpose() * r - Mat3::Identity()).norm();
  if (!(orth <= 1e-6) || r.determinant() < 0.0) {
    goal.fail("rotation", "not a rotation (|RᵀR − I| = " + std::to_string(orth) +
                              ", det = " + std::to_string(r.determinant()) + ")");
  }
  // Project onto the nearest rotation so that the IK sees an exact one.
  return Eigen::Quaterniond(r).normalized().toRotationMatrix();
}

TaskGoal parse_goal(const util::ConfigNode& g, double run_s) {
  g.only_keys(
      {"start_s", "duration_s", "position", "rotation", "quaternion_wxyz", "zyx_rad", "note"});
  TaskGoal goal;
  goal.start_s = g.number_in("start_s", 0.0, run_s);
  goal.duration_s = g.positive("duration_s");
  const auto p = g.fixed_numbers<3>("position");
  goal.pose.position = Vec3(p[0], p[1], p[2]);
  goal.pose.rotation = parse_rotation(g);
  return goal;
}

int parse_actuator(const util::ConfigNode& e, const std::string& key, bool allow_all) {
  const std::string name = e.text(key);
  if (allow_all && name == "all") return -1;
  const std::optional<int> idx = actuator_index(name);
  if (!idx) {
    e.fail(key, "unknown actuator '" + name + "' (rotor1..rotor4, joint1, joint2" +
                    (allow_all ? ", all)" : ")"));
  }
  return *idx;
}

ScenarioEvent parse_event(const util::ConfigNode& e, double run_s) {
  ScenarioEvent ev;
  const std::string type = e.text("type");
  if (type == "payload_attach") {
    e.only_keys({"at_s", "type", "mass_kg", "note"});
    ev.type = EventType::kPayloadAttach;
    ev.payload_kg = e.number_in("mass_kg", 1e-6, 10.0);
    char buf[48];
    std::snprintf(buf, sizeof buf, "payload +%g kg", ev.payload_kg);
    ev.label = buf;
  } else if (type == "payload_release") {
    e.only_keys({"at_s", "type", "note"});
    ev.type = EventType::kPayloadRelease;
    ev.label = "payload released";
  } else if (type == "fault") {
    e.only_keys(
        {"at_s", "type", "actuator", "loss", "drag_ratio_gain", "ramp_s", "duration_s", "note"});
    ev.type = EventType::kFault;
    ev.fault.actuator = parse_actuator(e, "actuator", false);
    ev.fault.loss = e.number_in("loss", 0.0, 1.0);
    ev.fault.drag_ratio_gain = e.has("drag_ratio_gain") ? e.positive("drag_ratio_gain") : 1.0;
    if (ev.fault.drag_ratio_gain != 1.0 && ev.fault.actuator >= 4) {
      e.fail("drag_ratio_gain", "only rotors have a drag ratio");
    }
    ev.fault.ramp_s = e.has("ramp_s") ? e.non_negative("ramp_s") : 0.0;
    if (e.has("duration_s")) ev.fault.duration_s = e.positive("duration_s");
    ev.label = actuator_name(ev.fault.actuator) + " " + percent(ev.fault.loss);
    if (ev.fault.ramp_s > 0.0) ev.label += " ramp";
  } else if (type == "fault_clear") {
    e.only_keys({"at_s", "type", "actuator", "note"});
    ev.type = EventType::kFaultClear;
    ev.clear_actuator = parse_actuator(e, "actuator", true);
    ev.label =
        "clear " + (ev.clear_actuator < 0 ? std::string("all") : actuator_name(ev.clear_actuator));
  } else {
    e.fail("type", "unknown event type '" + type +
                       "' (payload_attach, payload_release, fault, fault_clear)");
  }
  ev.time_s = e.number_in("at_s", 0.0, run_s);
  return ev;
}

WrenchSpec parse_wrench(const util::ConfigNode& w, double run_s) {
  w.only_keys({"start_s", "rise_s", "hold_s", "fall_s", "force", "torque", "note"});
  WrenchSpec spec;
  spec.start_s = w.number_in("start_s", 0.0, run_s);
  spec.rise_s = w.has("rise_s") ? w.non_negative("rise_s") : 0.0;
  spec.fall_s = w.has("fall_s") ? w.non_negative("fall_s") : 0.0;
  if (w.has("hold_s")) spec.hold_s = w.non_negative("hold_s");
  if (!w.has("force") && !w.has("torque")) w.fail("", "give force, torque or both");
  if (w.has("force")) spec.force = w.fixed_numbers<3>("force");
  if (w.has("torque")) spec.torque = w.fixed_numbers<3>("torque");
  return spec;
}

// The plant block: the true vehicle and the unmodelled dynamics (deploy/scenarios/README.md).
PlantEffects parse_plant(const util::ConfigNode& p, double run_s) {
  p.only_keys({"vehicle", "random_vehicle", "rotor_lag_ms", "servo_lag_ms", "sensor_delay_periods",
               "command_delay_periods", "wrenches"});
  PlantEffects e;
  if (p.has("vehicle")) {
    // Relative to the scenario file's folder.
    const std::filesystem::path file = p.text("vehicle");
    e.vehicle = file.is_absolute() || p.file().empty()
                    ? file.string()
                    : (std::filesystem::path(p.file()).parent_path() / file).string();
  }
  if (p.has("random_vehicle")) {
    const util::ConfigNode r = p.child("random_vehicle");
    r.only_keys({"body_mass", "link_mass", "inertia", "thrust_coefficient", "drag_ratio"});
    const auto spread = [&](const char* key) {
      return r.has(key) ? r.number_in(key, 0.0, 0.9) : 0.0;
    };
    e.random_vehicle = {spread("body_mass"), spread("link_mass"), spread("inertia"),
                        spread("thrust_coefficient"), spread("drag_ratio")};
  }
  if (p.has("rotor_lag_ms")) {
    const auto lag = p.fixed_numbers<2>("rotor_lag_ms");
    if (!(lag[0] >= 0 && lag[0] <= 1000 && lag[1] >= 0 && lag[1] <= 1000)) {
      p.fail("rotor_lag_ms", "expected [up, down], each 0 to 1000 ms");
    }
    e.rotor_lag_up_s = lag[0] * 1e-3;
    e.rotor_lag_down_s = lag[1] * 1e-3;
  }
  if (p.has("servo_lag_ms")) e.servo_lag_s = p.number_in("servo_lag_ms", 0.0, 1000.0) * 1e-3;
  const auto periods = [&](const char* key) {
    if (!p.has(key)) return 0;
    const long n = p.integer(key);
    if (n < 0 || n > 1000) p.fail(key, "must be 0 to 1000 periods");
    return static_cast<int>(n);
  };
  e.sensor_delay_periods = periods("sensor_delay_periods");
  e.command_delay_periods = periods("command_delay_periods");
  if (p.has("wrenches")) {
    const util::ConfigNode list(p.raw()["wrenches"], p.file(), p.key_path("wrenches"));
    for (const util::ConfigNode& w : list.items()) {
      if (!w.is_map()) w.fail("", "expected a mapping");
      e.wrenches.push_back(parse_wrench(w, run_s));
    }
  }
  return e;
}

}  // namespace

std::optional<int> actuator_index(std::string_view name) {
  for (int i = 0; i < kActuatorCount; ++i) {
    if (name == kActuatorNames[i]) return i;
  }
  return std::nullopt;
}

std::string actuator_name(int index) {
  if (index < 0 || index >= kActuatorCount) return "actuator" + std::to_string(index);
  return kActuatorNames[index];
}

Scenario parse_scenario(const util::ConfigNode& root) {
  root.only_keys({"name", "description", "duration_s", "control_rate_hz", "seed", "initial_zeta",
                  "noise", "plant", "goals", "events"});
  Scenario sc;
  sc.file = root.file();
  sc.name = root.text("name");
  sc.description = root.text_or("description", "");
  sc.duration_s = root.number_in("duration_s", 1e-3, 1e5);
  sc.control_rate_hz =
      root.has("control_rate_hz") ? root.number_in("control_rate_hz", 10.0, 1e5) : 1000.0;
  const long seed = root.integer_or("seed", 1);
  if (seed < 0) root.fail("seed", "must not be negative");
  sc.seed = static_cast<std::uint64_t>(seed);
  const auto z = root.fixed_numbers<6>("initial_zeta");
  for (int i = 0; i < 6; ++i) sc.initial_zeta[i] = z[i];

  if (root.has("noise")) {
    const util::ConfigNode n = root.child("noise");
    n.only_keys({"enabled", "mean", "std"});
    sc.noise.enabled = n.boolean_or("enabled", true);
    sc.noise.mean = n.number_or("mean", 0.0);
    sc.noise.stddev = n.has("std") ? n.non_negative("std") : 0.0;
  } else {
    sc.noise.enabled = false;
  }

  if (root.has("plant")) {
    sc.plant = parse_plant(root.child("plant"), sc.duration_s);
  }

  if (root.has("goals")) {
    const util::ConfigNode goals(root.raw()["goals"], root.file(), "goals");
    for (const util::ConfigNode& g : goals.items()) {
      if (!g.is_map()) g.fail("", "expected a mapping");
      TaskGoal goal = parse_goal(g, sc.duration_s);
      if (!sc.goals.empty() && goal.start_s < sc.goals.back().start_s) {
        g.fail("start_s", "goals must be in order of start time");
      }
      sc.goals.push_back(goal);
    }
  }
  if (root.has("events")) {
    const util::ConfigNode events(root.raw()["events"], root.file(), "events");
    for (const util::ConfigNode& e : events.items()) {
      if (!e.is_map()) e.fail("", "expected a mapping");
      sc.events.push_back(parse_event(e, sc.duration_s));
    }
    std::stable_sort(
        sc.events.begin(), sc.events.end(),
        [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.time_s < b.time_s; });
  }
  return sc;
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(util::ConfigNode::load_file(path));
}

void check_reachable(const Scenario& scenario, const ArmGeometry& arm) {
  for (std::size_t i = 0; i < scenario.goals.size(); ++i) {
    if (!inverse_kinematics(arm, scenario.goals[i].pose)) {
      throw ConfigError(scenario.file + ": key 'goals[" + std::to_string(i) +
                        "]': pose not reachable (link 1 horizontal) for this arm");
    }
  }
}

}  // namespace amsys::planning
