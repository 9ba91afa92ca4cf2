#include "amsys/services/service_options.hpp"

namespace amsys::services {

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

}  // namespace amsys::services
