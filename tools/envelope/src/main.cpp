// amsys-envelope: sweeps fault size x actuator x onset x the plant's vehicle x noise seed through
// the closed loop (common/sim/envelope) on every core, and writes DIR/envelope.json and, drawn by
// amsys-envelope-plot, DIR/envelope.png with the hover-trim feasibility boundary on the same axes
// (docs/control.md, "Fault envelope").
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/kinematics.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/sim/envelope.hpp"
#include "amsys/sim/runner.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

using namespace amsys;

namespace {

struct Flags {
  std::string out, scenario, vehicle, profile = "tuned", losses = "0,0.1,0.2,0.3,0.4,0.5,0.6";
  std::string actuators = "rotor1,rotor2,rotor3,rotor4,joint1,joint2", onsets = "4.5,10";
  std::string plant_vehicles, seeds = "1,2";
  unsigned jobs = 0;
  double recover_within_s = 2.0;
  bool no_plot = false;
  bool compare_degrade = false;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<double> numbers(const std::string& flag, const std::string& text, double lo,
                            double hi) {
  std::vector<double> out;
  for (const std::string& s : split(text)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || !(v >= lo && v <= hi)) {
      throw UsageError(flag + ": '" + s + "' is not a number in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
    }
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(flag + ": give at least one value");
  return out;
}

sim::EnvelopeAxes axes_from(const Flags& f, const planning::Scenario& base,
                            const std::string& default_plant_vehicles) {
  sim::EnvelopeAxes a;
  a.losses = numbers("--losses", f.losses, 0.0, 0.99);
  for (const std::string& name : split(f.actuators)) {
    const auto index = planning::actuator_index(name);
    if (!index) throw UsageError("--actuators: unknown actuator '" + name + "'");
    a.actuators.push_back(*index);
  }
  if (a.actuators.empty()) throw UsageError("--actuators: give at least one");
  a.onsets_s = numbers("--onsets", f.onsets, 0.0, base.duration_s);
  const std::string vehicles = f.plant_vehicles.empty() ? default_plant_vehicles : f.plant_vehicles;
  for (const std::string& v : split(vehicles)) {
    if (v != "nominal" && !std::filesystem::exists(v)) {
      throw UsageError("--plant-vehicles: no file '" + v + "'");
    }
    a.vehicles.push_back(v == "nominal" ? "" : v);
  }
  for (const double s : numbers("--seeds", f.seeds, 0.0, 1e15)) {
    a.seeds.push_back(static_cast<std::uint64_t>(s));
  }
  return a;
}

// The arm where the scenario holds it at the end: the last goal's pose (else the start).
model::Vec8 held_pose(const planning::Scenario& sc, const model::VehicleParams& v) {
  planning::Vec6 zeta = sc.initial_zeta;
  if (!sc.goals.empty()) {
    if (const auto z =
            planning::inverse_kinematics(runtime::arm_geometry(v), sc.goals.back().pose)) {
      zeta = *z;
    }
  }
  return runtime::q_of_zeta(zeta);
}

nlohmann::json boundary(const model::VehicleParams& v, const model::Vec8& q) {
  const model::Vec6 lo = sim::ScenarioRunner::controller_u_min();
  const model::Vec6 hi = sim::ScenarioRunner::controller_u_max();
  nlohmann::json out;
  for (int j = 0; j < planning::kActuatorCount; ++j) {
    nlohmann::json b;
    for (const bool payload : {false, true}) {
      const char* key = payload ? "payload" : "no_payload";
      b["controller_limits"][key] = sim::max_feasible_loss(v, j, payload, q, lo, hi);
      b["physical_limits"][key] = sim::max_feasible_loss(v, j, payload, q, v.u_min, v.u_max);
    }
    out[planning::actuator_name(j)] = b;
  }
  return out;
}

// Per actuator: the smallest swept loss at which some point of the grid (of the given
// degradation setting) does not hold, or (`diverged`) diverges.
nlohmann::json first_loss(const std::vector<sim::EnvelopePoint>& points, bool give_up_heading,
                          bool diverged) {
  nlohmann::json out;
  for (const sim::EnvelopePoint& p : points) {
    if (p.give_up_heading != give_up_heading) continue;
    const std::string name = planning::actuator_name(p.actuator);
    if (!out.contains(name)) out[name] = nullptr;
    const bool fails = diverged ? p.diverged : !p.holds;
    if (fails && (out[name].is_null() || p.loss < out[name].get<double>())) out[name] = p.loss;
  }
  return out;
}

std::string percent(const nlohmann::json& loss) {
  return loss.is_null() ? "no swept loss"
                        : std::to_string(std::lround(loss.get<double>() * 100)) + " %";
}

// Runs the plot script without a shell; true when it exits 0.
bool run_plot(const std::string& plot, const std::string& json, const std::string& png) {
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    execl(plot.c_str(), plot.c_str(), json.c_str(), png.c_str(), static_cast<char*>(nullptr));
    std::perror(plot.c_str());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return false;
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Sweeps fault size x actuator x onset x the plant's vehicle x noise seed through the closed "
      "loop (amsys-sim's runner, in parallel) and writes DIR/envelope.json and DIR/envelope.png: "
      "where passive fault tolerance holds (no divergence, no limit violation, end-effector back "
      "within 1 cm within --recover-within s) and the hover-trim feasibility boundary; with "
      "--compare-degrade, with the profile's degradation past the boundary on and off.",
      "amsys-envelope"};
  util::CommonOptions common;
  Flags f;
  app.add_option("--out", f.out, "folder for envelope.json and envelope.png (created)")->required();
  app.add_option("--scenario", f.scenario,
                 "base scenario, one fault added per point (default: the shipped "
                 "deploy/scenarios/envelope.yaml)");
  app.add_option("--profile", f.profile, "controller profile")->capture_default_str();
  app.add_option("--config", common.config,
                 "controller profiles file (default: deploy/config/controller.yaml)");
  app.add_option("--vehicle", f.vehicle, "nominal vehicle (default: deploy/config/vehicle.yaml)");
  app.add_option("--losses", f.losses, "efficiency losses, comma-separated, 0..0.99")
      ->capture_default_str();
  app.add_option("--actuators", f.actuators, "faulty actuators, comma-separated")
      ->capture_default_str();
  app.add_option("--onsets", f.onsets, "fault onsets, s of plant time, comma-separated")
      ->capture_default_str();
  app.add_option("--plant-vehicles", f.plant_vehicles,
                 "the plant's vehicles, comma-separated files or 'nominal' (default: nominal and "
                 "the shipped deploy/config/vehicles/heavy-battery.yaml)");
  app.add_option("--seeds", f.seeds, "noise seeds, comma-separated")->capture_default_str();
  app.add_option("--jobs", f.jobs, "parallel runs (default: one per core)");
  app.add_option("--recover-within", f.recover_within_s,
                 "a point holds if the EE error is back under 1 cm within this many s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-plot", f.no_plot, "write envelope.json only");
  app.add_flag("--compare-degrade", f.compare_degrade,
               "run every point twice, with the profile's degradation past the feasibility "
               "boundary (give_up_heading, docs/control.md) on and off; envelope.json and "
               "envelope.png have both");
  util::add_log_option(app, common);

  return util::run_main(app, argc, argv, common, [&]() -> int {
    const std::string exe = argv[0];
    const std::string scenario_file =
        f.scenario.empty() ? util::shipped_file(exe, "deploy/scenarios/envelope.yaml") : f.scenario;
    const planning::Scenario base = planning::load_scenario(scenario_file);
    const std::string vehicle_file =
        f.vehicle.empty() ? model::default_vehicle_file(exe) : f.vehicle;
    const model::VehicleParams nominal = model::load_vehicle_params(vehicle_file);
    const std::string controller_file =
        common.config.empty() ? control::default_controller_file(exe) : common.config;
    const control::ControllerProfile profile =
        control::load_controller_profile(controller_file, f.profile);
    const sim::EnvelopeAxes axes = axes_from(
        f, base, "nominal," + util::shipped_file(exe, "deploy/config/vehicles/heavy-battery.yaml"));
    std::filesystem::create_directories(f.out);

    const bool tty = isatty(STDERR_FILENO) != 0;
    const auto t0 = std::chrono::steady_clock::now();
    // The profile as given; with --compare-degrade also with its degradation the other way.
    std::vector<control::ControllerProfile> profiles{profile};
    if (f.compare_degrade) {
      profiles.push_back(profile);
      profiles.back().degradation.give_up_heading = !profile.degradation.give_up_heading;
    }
    const std::size_t total = axes.size() * profiles.size();
    std::vector<sim::EnvelopePoint> points;
    for (const control::ControllerProfile& prof : profiles) {
      const std::size_t before = points.size();
      const std::vector<sim::EnvelopePoint> part = sim::run_envelope(
          base, nominal, prof, axes, {f.recover_within_s}, f.jobs, [&](std::size_t done) {
            if (tty) std::fprintf(stderr, "\r%zu / %zu runs", before + done, total);
          });
      points.insert(points.end(), part.begin(), part.end());
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (tty) std::fputc('\n', stderr);

    nlohmann::json j;
    j["run"] = {{"scenario_file", scenario_file},
                {"profile", profile.name},
                {"controller_file", controller_file},
                {"vehicle_file", vehicle_file},
                {"runs", points.size()},
                {"wall_time_s", wall},
                {"recover_within_s", f.recover_within_s},
                {"give_up_heading", profile.degradation.give_up_heading},
                {"compare_degrade", f.compare_degrade}};
    j["boundary"] = boundary(nominal, held_pose(base, nominal));
    const bool given = profile.degradation.give_up_heading;
    j["breaks_at"] = first_loss(points, given, false);
    j["diverges_from"] = first_loss(points, given, true);
    if (f.compare_degrade) {
      for (const bool on : {true, false}) {
        j["by_degradation"][on ? "on" : "off"] = {{"breaks_at", first_loss(points, on, false)},
                                                  {"diverges_from", first_loss(points, on, true)}};
      }
    }
    j["points"] = sim::envelope_json(points);
    const std::string json_path = f.out + "/envelope.json";
    std::ofstream(json_path) << j.dump(1) << '\n';
    std::size_t holding = 0;
    for (const sim::EnvelopePoint& p : points) holding += p.holds ? 1 : 0;
    std::printf("%s: %zu runs in %.1f s, %zu hold\n", json_path.c_str(), points.size(), wall,
                holding);
    for (const auto& [name, loss] : j["breaks_at"].items()) {
      const auto& b = j["boundary"][name];
      std::string says =
          "breaks at " + percent(loss) + ", diverges from " + percent(j["diverges_from"][name]);
      if (f.compare_degrade) {
        const auto& other = j["by_degradation"][given ? "off" : "on"];
        says += std::string(" (degradation ") + (given ? "off" : "on") + ": " +
                percent(other["breaks_at"][name]) + ", " + percent(other["diverges_from"][name]) +
                ")";
      }
      std::printf(
          "  %-7s %s; hover trim within the controller's limits up to %.0f %% "
          "(payload %.0f %%), physical limits %.0f %% (payload %.0f %%)\n",
          name.c_str(), says.c_str(), b["controller_limits"]["no_payload"].get<double>() * 100,
          b["controller_limits"]["payload"].get<double>() * 100,
          b["physical_limits"]["no_payload"].get<double>() * 100,
          b["physical_limits"]["payload"].get<double>() * 100);
    }
    if (!f.no_plot) {
      const std::string plot =
          (std::filesystem::path(exe).parent_path() / "amsys-envelope-plot").string();
      if (!run_plot(plot, json_path, f.out + "/envelope.png")) {
        std::fprintf(stderr, "amsys-envelope: error: %s failed to draw %s/envelope.png\n",
                     plot.c_str(), f.out.c_str());
        return kExitFailure;
      }
    }
    return kExitOk;
  });
}
