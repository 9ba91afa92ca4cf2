#pragma once
// Flags every service takes beyond the common ones, and the files they name.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/util/cli.hpp"

namespace amsys::runtime {

struct ServiceOptions {
  util::CommonOptions common;
  std::string mode = "realtime";  // realtime | lockstep
  std::string scenario;           // scenario file (times, goals, events, seed)
  std::string vehicle;            // vehicle.yaml; empty: the shipped one
  std::string profile = control::kDefaultProfile;
  int cpu = -1;          // --cpu: pin the service (and the DDS threads it starts) to this core
  int rt_priority = 0;   // --rt-priority: SCHED_FIFO priority 1..99; 0: normal scheduling
  bool no_idle = false;  // --no-idle: hold /dev/cpu_dma_latency at 0 for the process's life
  bool lockstep() const { return mode == "lockstep"; }
};

// --dds, --domain, --dds-interface, --log-level, --mode, --cpu, --rt-priority, --no-idle, and (when
// asked)
// --scenario, --vehicle, --config (controller.yaml) with --profile.
void add_service_options(CLI::App& app, ServiceOptions& o, bool scenario, bool vehicle,
                         bool controller);

// Loaders that resolve the shipped defaults next to the executable (build/bin/../../deploy).
model::VehicleParams load_vehicle(const ServiceOptions& o, const char* argv0);
control::ControllerProfile load_profile(const ServiceOptions& o, const char* argv0);
std::optional<planning::Scenario> load_scenario_if_given(const ServiceOptions& o);

// The plant's own vehicle and unmodelled dynamics as flags (amsys-plant and amsys-sim): they
// override the scenario's plant block (deploy/scenarios/README.md, "Plant").
struct PlantEffectFlags {
  std::string plant_vehicle;      // --plant-vehicle FILE
  std::string rotor_lag;          // --rotor-lag UP_MS,DOWN_MS
  std::optional<int> loop_delay;  // --loop-delay N
  // Throws UsageError naming the flag when --rotor-lag is not two numbers 0..1000.
  PlantEffectOverrides overrides() const;
};
void add_plant_effect_flags(CLI::App& app, PlantEffectFlags& f);
// One line for the log: what the plant does that the controller is not told ("" when nothing).
std::string describe_plant_effects(const model::PlantOptions& p, const model::VehicleParams& truth,
                                   const model::VehicleParams& nominal);

// Applies --cpu, --rt-priority and --no-idle to the calling thread (the process, for --no-idle);
// call it before the participant is created so the DDS threads inherit both. A refused SCHED_FIFO
// is logged as a warning (normal scheduling goes on); a core this machine does not have is a
// UsageError.
void apply_scheduling(const ServiceOptions& o);

}  // namespace amsys::runtime
