// amsys-sim: the whole closed loop in one process (plant + sensor noise + estimator + planner +
// controller + scenario events), deterministic for a seed. Writes one CSV per signal group and
// metrics.json into --out.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/service_options.hpp"
#include "amsys/sim/runner.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"

namespace {

// A one-line bar on stderr, redrawn in place; only when stderr is a terminal.
void draw_progress(double fraction) {
  const int width = 40;
  const int filled = static_cast<int>(fraction * width + 0.5);
  std::fprintf(stderr, "\r[%.*s%*s] %3d %%", filled,
               "========================================", width - filled, "",
               static_cast<int>(fraction * 100.0 + 0.5));
  if (fraction >= 1.0) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace amsys;
  CLI::App app{
      "Runs a scenario through the whole closed loop in one process and writes one CSV per "
      "signal group (truth, measurement, estimate, reference, command, dob, faults, "
      "constraints) and metrics.json into --out. Deterministic for a seed.",
      "amsys-sim"};
  util::CommonOptions common;
  std::string scenario_file, out_dir, profile_name = control::kDefaultProfile, vehicle_file;
  std::uint64_t seed = 0;
  bool no_noise = false, no_faults = false, no_payload = false, quiet = false;
  int decimate = 10, substeps = 1;
  app.add_option("--scenario", scenario_file, "scenario file (deploy/scenarios/*.yaml)")
      ->required();
  app.add_option("--out", out_dir, "folder for the CSV files and metrics.json (created)")
      ->required();
  app.add_option("--profile", profile_name, "controller profile: paper, paper-stable, tuned, ...")
      ->capture_default_str();
  auto* seed_opt = app.add_option("--seed", seed, "noise seed (default: the scenario's)");
  app.add_flag("--no-noise", no_noise, "no sensor noise");
  app.add_flag("--no-faults", no_faults, "drop the scenario's fault events (payload stays)");
  app.add_flag("--no-payload", no_payload, "drop the scenario's payload events");
  app.add_option("--config", common.config,
                 "controller profiles file (default: deploy/config/controller.yaml)");
  app.add_option("--vehicle", vehicle_file,
                 "vehicle parameters file (default: deploy/config/vehicle.yaml)");
  app.add_option("--decimate", decimate, "write one CSV row every N control steps (1: all)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  app.add_option("--substeps", substeps, "plant RK4 steps per control period")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_flag("--quiet", quiet, "no progress bar");
  runtime::PlantEffectFlags effects;
  runtime::add_plant_effect_flags(app, effects);
  util::add_log_option(app, common);

  return util::run_main(app, argc, argv, common, [&]() -> int {
    const std::string exe = argv[0];
    const planning::Scenario scenario = planning::load_scenario(scenario_file);
    if (vehicle_file.empty()) {
      const std::string def = model::default_vehicle_file(exe);
      if (std::filesystem::exists(def)) vehicle_file = def;
    }
    const model::VehicleParams vehicle = vehicle_file.empty()
                                             ? model::default_vehicle_params()
                                             : model::load_vehicle_params(vehicle_file);
    const std::string controller_file =
        common.config.empty() ? control::default_controller_file(exe) : common.config;
    const control::ControllerProfile profile =
        control::load_controller_profile(controller_file, profile_name);

    sim::RunOptions options;
    if (*seed_opt) options.seed = seed;
    options.noise = !no_noise;
    options.faults = !no_faults;
    options.payload = !no_payload;
    options.plant_substeps = substeps;
    options.plant_vehicle = effects.plant_vehicle;
    options.plant_overrides = effects.overrides();
    options.out_dir = out_dir;
    options.csv_decimation = decimate;
    if (!quiet && isatty(STDERR_FILENO)) options.progress = draw_progress;

    sim::ScenarioRunner runner(scenario, vehicle, profile, options);
    runner.run_info()["controller_file"] = controller_file;
    runner.run_info()["vehicle_file"] = vehicle_file.empty() ? "built-in" : vehicle_file;
    const std::string told_not = runtime::describe_plant_effects(
        runner.plant().options(), runner.plant_node().vehicle(), vehicle);
    runner.run_info()["plant_effects"] = told_not.empty() ? "none" : told_not;
    if (!told_not.empty())
      std::fprintf(stderr, "not told to the controller: %s\n", told_not.c_str());
    const sim::Metrics m = runner.run();
    std::printf(
        "%s: %s, profile %s, seed %llu: %s; EE error RMS %.2f mm, max %.2f mm; "
        "limit violations %llu; real-time factor %.0f\n",
        out_dir.c_str(), scenario.name.c_str(), profile.name.c_str(),
        static_cast<unsigned long long>(runner.seed()),
        m.diverged ? ("DIVERGED at " + std::to_string(*m.diverged_at_s) + " s").c_str()
                   : "no divergence",
        m.overall.ee_rms_m * 1e3, m.overall.ee_max_m * 1e3,
        static_cast<unsigned long long>(m.limit_violation_steps), m.real_time_factor);
    return kExitOk;
  });
}
