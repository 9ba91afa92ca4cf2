#include "amsys/runtime/service_options.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/system.hpp"

namespace amsys::runtime {

void add_service_options(CLI::App& app, ServiceOptions& o, bool scenario, bool vehicle,
                         bool controller) {
  util::add_common_options(app, o.common,
                           controller ? "controller profiles file (default: the shipped "
                                        "deploy/config/controller.yaml)"
                                      : "");
  app.add_option("--mode", o.mode,
                 "realtime: the plant steps on the wall clock; lockstep: the plant waits for "
                 "each command (deterministic)")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();
  app.add_option("--cpu", o.cpu,
                 "pin the service and its DDS threads to this CPU core (default: unpinned)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rt-priority", o.rt_priority,
                 "realtime mode: run the service and its DDS threads under SCHED_FIFO at this "
                 "priority, 1-99 (needs root or CAP_SYS_NICE; refused: a warning, normal "
                 "scheduling); 0: normal scheduling; not applied in lockstep mode")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  app.add_flag("--no-idle", o.no_idle,
               "hold /dev/cpu_dma_latency at 0 while the service runs: no core sleeps deeper "
               "than polling (needs root; refused: a warning)");
  if (scenario) app.add_option("--scenario", o.scenario, "scenario file (deploy/scenarios/*.yaml)");
  if (vehicle) {
    app.add_option("--vehicle", o.vehicle,
                   "vehicle parameters (default: the shipped deploy/config/vehicle.yaml)");
  }
  if (controller) {
    app.add_option("--profile", o.profile, "controller profile: paper, paper-stable or tuned")
        ->capture_default_str();
  }
}

void add_plant_effect_flags(CLI::App& app, PlantEffectFlags& f) {
  app.add_option("--plant-vehicle", f.plant_vehicle,
                 "the plant's own vehicle file, apart from --vehicle (the nominal model the "
                 "estimator and controller are given); default: the scenario's plant.vehicle, "
                 "else --vehicle")
      ->check(CLI::ExistingFile);
  app.add_option("--rotor-lag", f.rotor_lag,
                 "first-order rotor thrust lag UP_MS,DOWN_MS (e.g. 25,50); overrides the "
                 "scenario's plant.rotor_lag_ms; 0,0: none");
  app.add_option("--loop-delay", f.loop_delay,
                 "periods of delay in the loop, split between the measurement and the command as "
                 "the scenario's plant block splits them (else half each, the odd one on the "
                 "command); overrides the scenario's")
      ->check(CLI::Range(0, 1000));
}

PlantEffectOverrides PlantEffectFlags::overrides() const {
  PlantEffectOverrides o;
  o.loop_delay_periods = loop_delay;
  if (!rotor_lag.empty()) {
    double up = 0, down = 0;
    char rest = 0;
    if (std::sscanf(rotor_lag.c_str(), "%lf,%lf%c", &up, &down, &rest) != 2 || !(up >= 0) ||
        !(down >= 0) || up > 1000 || down > 1000) {
      throw UsageError("--rotor-lag '" + rotor_lag +
                       "': expected UP_MS,DOWN_MS, each 0 to 1000 (e.g. 25,50)");
    }
    o.rotor_lag_ms = std::array<double, 2>{up, down};
  }
  return o;
}

namespace {

// Two vehicle sources name the same file when their canonical paths are equal (a relative and an
// absolute path, a symlink); "built-in" and files that do not exist compare as written.
bool same_source(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::error_code ea, eb;
  const std::filesystem::path ca = std::filesystem::canonical(a, ea);
  const std::filesystem::path cb = std::filesystem::canonical(b, eb);
  return !ea && !eb && ca == cb;
}

}  // namespace

std::string describe_plant_effects(const model::PlantOptions& p, const model::VehicleParams& truth,
                                   const model::VehicleParams& nominal) {
  std::ostringstream out;
  const char* sep = "";
  if (!same_source(truth.source, nominal.source)) {
    out << sep << "plant vehicle " << truth.source;
    sep = ", ";
  }
  if (p.lag.rotor_up_s > 0 || p.lag.rotor_down_s > 0) {
    out << sep << "rotor lag " << p.lag.rotor_up_s * 1e3 << "/" << p.lag.rotor_down_s * 1e3
        << " ms";
    sep = ", ";
  }
  if (p.lag.servo_s > 0) {
    out << sep << "servo lag " << p.lag.servo_s * 1e3 << " ms";
    sep = ", ";
  }
  if (p.sensor_delay_steps > 0 || p.command_delay_steps > 0) {
    out << sep << "delay " << p.sensor_delay_steps << "+" << p.command_delay_steps
        << " periods (measurement+command)";
    sep = ", ";
  }
  if (!p.wrenches.empty()) out << sep << p.wrenches.size() << " external wrench(es)";
  return out.str();
}

model::VehicleParams load_vehicle(const ServiceOptions& o, const char* argv0) {
  return model::load_vehicle_params(o.vehicle.empty() ? model::default_vehicle_file(argv0)
                                                      : o.vehicle);
}

control::ControllerProfile load_profile(const ServiceOptions& o, const char* argv0) {
  const std::string file =
      o.common.config.empty() ? control::default_controller_file(argv0) : o.common.config;
  return control::load_controller_profile(file, o.profile);
}

std::optional<planning::Scenario> load_scenario_if_given(const ServiceOptions& o) {
  if (o.scenario.empty()) return std::nullopt;
  return planning::load_scenario(o.scenario);
}

void apply_scheduling(const ServiceOptions& o) {
  if (o.no_idle) {
    std::string why;
    if (util::try_hold_cpu_dma_latency_zero(why)) {
      spdlog::info("--no-idle: /dev/cpu_dma_latency held at 0");
    } else {
      spdlog::warn("--no-idle: {}; idle states stay as they are", why);
    }
  }
  if (o.cpu >= 0) {
    const int cores = static_cast<int>(std::thread::hardware_concurrency());
    if (cores > 0 && o.cpu >= cores) {
      throw UsageError("--cpu " + std::to_string(o.cpu) + ": this machine has cores 0.." +
                       std::to_string(cores - 1));
    }
    util::pin_to_cpu(o.cpu);
    spdlog::info("pinned to CPU {}", o.cpu);
  }
  if (o.rt_priority > 0 && o.lockstep()) {
    // A lockstep loop runs flat out on every core; under SCHED_FIFO it would starve the
    // recorder and the launcher, and its results do not depend on timing anyway.
    spdlog::info("lockstep mode: --rt-priority {} not applied", o.rt_priority);
  } else if (o.rt_priority > 0) {
    if (util::try_realtime_priority(o.rt_priority)) {
      spdlog::info("SCHED_FIFO priority {}", o.rt_priority);
      // A realtime loop must not wait for its own code to be read back from disk: the kernel
      // reclaims file pages that look idle (here DAMON's pageout scheme does it to pages idle
      // for a minute), and the first touch afterwards stalls for tens of milliseconds.
      std::string why;
      if (util::try_lock_memory(why)) {
        spdlog::info("memory locked (mlockall)");
      } else {
        spdlog::warn("--rt-priority {}: cannot lock memory ({}); pages may be reclaimed",
                     o.rt_priority, why);
      }
    } else {
      spdlog::warn(
          "--rt-priority {}: SCHED_FIFO not permitted here (needs root or "
          "CAP_SYS_NICE); running with normal scheduling",
          o.rt_priority);
    }
  }
}

}  // namespace amsys::runtime
