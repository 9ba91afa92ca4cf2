// The plant's own vehicle and its unmodelled dynamics reach the plant only (docs/model.md §16):
// the controller and the estimator are designed from the nominal vehicle whatever the plant flies,
// and a scenario's plant block is read, checked and applied as written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/sim/runner.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"

using namespace amsys;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

control::ControllerProfile tuned() {
  return control::load_controller_profile(kRoot + "/deploy/config/controller.yaml", "tuned");
}

planning::Scenario hover() {
  return planning::load_scenario(kRoot + "/deploy/scenarios/hover.yaml");
}

model::VehicleParams nominal() {
  return model::load_vehicle_params(kRoot + "/deploy/config/vehicle.yaml");
}

planning::Scenario scenario_from(const std::string& yaml, const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << yaml;
  return planning::load_scenario(path);
}

void expect_same_design(const control::ControllerDesign& a, const control::ControllerDesign& b) {
  EXPECT_EQ(a.nominal_inertia(), b.nominal_inertia());
  EXPECT_EQ(a.dob_bandwidth(), b.dob_bandwidth());
  EXPECT_EQ(a.rigid_body_inertia(), b.rigid_body_inertia());
  EXPECT_EQ(a.nominal_vehicle().body_mass, b.nominal_vehicle().body_mass);
  EXPECT_EQ(a.nominal_vehicle().kf, b.nominal_vehicle().kf);
  EXPECT_EQ(a.nominal_vehicle().link1_mass, b.nominal_vehicle().link1_mass);
  EXPECT_EQ(a.estimator_config().kf_inertia, b.estimator_config().kf_inertia);
}

}  // namespace

TEST(PlantMismatch, PlantVehicleReachesThePlantOnlyNotTheControllerDesign) {
  const model::VehicleParams nom = nominal();
  sim::RunOptions plain;
  sim::RunOptions heavy;
  heavy.plant_vehicle = kRoot + "/deploy/config/vehicles/heavy-battery.yaml";
  const sim::ScenarioRunner a(hover(), nom, tuned(), plain);
  const sim::ScenarioRunner b(hover(), nom, tuned(), heavy);
  expect_same_design(a.controller().design(), b.controller().design());
  EXPECT_EQ(b.controller().design().nominal_vehicle().body_mass, nom.body_mass);
  // The plant flies the heavier vehicle; its firmware's failsafe keeps the nominal model.
  EXPECT_NEAR(b.plant_node().vehicle().body_mass, 1.15 * nom.body_mass, 1e-9);
  EXPECT_EQ(b.plant().params().body_mass, b.plant_node().vehicle().body_mass);
  EXPECT_EQ(b.plant_node().nominal().body_mass, nom.body_mass);
  EXPECT_EQ(a.plant_node().vehicle().body_mass, nom.body_mass);
}

TEST(PlantMismatch, ClosedLoopFliesTheHeavierVehicleAndFeelsIt) {
  const model::VehicleParams nom = nominal();
  sim::RunOptions plain;
  plain.noise = false;
  sim::RunOptions heavy = plain;
  heavy.plant_vehicle = kRoot + "/deploy/config/vehicles/heavy-battery.yaml";
  planning::Scenario sc = hover();
  sc.duration_s = 3.0;
  sc.goals.clear();
  sim::ScenarioRunner a(sc, nom, tuned(), plain), b(sc, nom, tuned(), heavy);
  const sim::Metrics ma = a.run(), mb = b.run();
  EXPECT_FALSE(mb.diverged);
  // The DOb takes up the missing weight: the steady thrust is about 15 % of the body's weight
  // higher than the nominal loop's.
  const double fa = a.last_record().u.head<4>().sum(), fb = b.last_record().u.head<4>().sum();
  EXPECT_NEAR(fb - fa, 0.15 * nom.body_mass * nom.g, 0.03 * nom.body_mass * nom.g);
  EXPECT_GT(mb.overall.ee_max_m, ma.overall.ee_max_m);  // the first moments tell
}

TEST(PlantMismatch, WornRotorsMakeLessThrustThanAskedFor) {
  const model::VehicleParams nom = nominal();
  const model::VehicleParams worn =
      model::load_vehicle_params(kRoot + "/deploy/config/vehicles/worn-rotors.yaml");
  model::PlantOptions o;
  o.noise = false;
  runtime::PlantNode node(nom, worn, o, runtime::FailsafeOptions{});
  EXPECT_NEAR(node.plant().options().thrust_scale[0], 0.92, 1e-6);
  // Same command, 8 % less thrust delivered.
  const model::Vec6 u = model::hover_inputs(nom, false);
  model::PlantCore exact(nom, o);
  model::PlantCore real(worn, node.plant().options());
  EXPECT_NEAR(real.step(u).u_clipped[0], 0.92 * exact.step(u).u_clipped[0], 1e-9);
  EXPECT_EQ(real.last().u_commanded, u);
}

TEST(PlantMismatch, RandomVehicleIsDrawnPerSeedWithinItsBounds) {
  const model::VehicleParams nom = nominal();
  planning::VehicleSpread spread;
  spread.body_mass = 0.15;
  spread.inertia = 0.30;
  spread.thrust_coefficient = 0.08;
  const model::VehicleParams a = runtime::perturbed_vehicle(nom, spread, 7);
  const model::VehicleParams again = runtime::perturbed_vehicle(nom, spread, 7);
  const model::VehicleParams other = runtime::perturbed_vehicle(nom, spread, 8);
  EXPECT_EQ(a.body_mass, again.body_mass);
  EXPECT_EQ(a.kf, again.kf);
  EXPECT_NE(a.body_mass, other.body_mass);
  double lo = 1e9, hi = -1e9;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const model::VehicleParams v = runtime::perturbed_vehicle(nom, spread, seed);
    const double r = v.body_mass / nom.body_mass;
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    EXPECT_GE(v.body_inertia(0, 0) / nom.body_inertia(0, 0), 0.70 - 1e-12);
    EXPECT_LE(v.body_inertia(0, 0) / nom.body_inertia(0, 0), 1.30 + 1e-12);
    for (std::size_t j = 0; j < 4; ++j) {
      EXPECT_LE(std::abs(v.kf[j] / nom.kf[j] - 1.0), 0.08 + 1e-12);
    }
    EXPECT_EQ(v.link1_mass, nom.link1_mass);  // no spread asked: exact
  }
  EXPECT_LT(lo, 0.87);  // the draw spans its bounds
  EXPECT_GT(hi, 1.13);
}

TEST(PlantMismatch, ScenarioPlantBlockIsReadAndApplied) {
  const planning::Scenario sc = scenario_from(R"(name: lagged
duration_s: 2
initial_zeta: [0, 0, 1, 0, 0.2, 0.1]
plant:
  vehicle: )" + kRoot + R"(/deploy/config/vehicles/heavy-arm.yaml
  random_vehicle: {body_mass: 0.1}
  rotor_lag_ms: [25, 50]
  servo_lag_ms: 20
  sensor_delay_periods: 2
  command_delay_periods: 3
  wrenches:
    - {start_s: 1, rise_s: 0.2, hold_s: 0.3, fall_s: 0.2, force: [1, 0, 0]}
)",
                                              "lagged.yaml");
  model::PlantOptions p = runtime::plant_options(&sc, 1000.0, 3, true, 1);
  EXPECT_EQ(p.lag.rotor_up_s, 0.025);
  EXPECT_EQ(p.lag.rotor_down_s, 0.050);
  EXPECT_EQ(p.lag.servo_s, 0.020);
  EXPECT_EQ(p.sensor_delay_steps, 2);
  EXPECT_EQ(p.command_delay_steps, 3);
  ASSERT_EQ(p.wrenches.size(), 1u);
  EXPECT_EQ(p.wrenches[0].force_world.x(), 1.0);
  EXPECT_EQ(p.wrenches[0].hold_s, 0.3);
  const model::VehicleParams nom = nominal();
  const model::VehicleParams truth = runtime::plant_vehicle(nom, &sc, "", 3);
  EXPECT_NEAR(truth.link1_mass, 1.2 * nom.link1_mass, 1e-12);  // the file
  EXPECT_NE(truth.body_mass, nom.body_mass);                   // the draw
  EXPECT_LE(std::abs(truth.body_mass / nom.body_mass - 1.0), 0.1 + 1e-12);
  // A flag overrides the file; --loop-delay keeps the scenario's split (2:3 of 10 -> 4 + 6).
  EXPECT_EQ(runtime::plant_vehicle(nom, nullptr, "", 3).body_mass, nom.body_mass);
  runtime::PlantEffectOverrides o;
  o.rotor_lag_ms = std::array<double, 2>{10, 20};
  o.loop_delay_periods = 10;
  runtime::apply_overrides(o, p);
  EXPECT_EQ(p.lag.rotor_up_s, 0.010);
  EXPECT_EQ(p.sensor_delay_steps, 4);
  EXPECT_EQ(p.command_delay_steps, 6);
}

TEST(PlantMismatch, BadPlantBlockIsRefusedWithTheKeyNamed) {
  const std::string head = "name: bad\nduration_s: 2\ninitial_zeta: [0, 0, 1, 0, 0.2, 0.1]\n";
  const auto refused = [&](const std::string& plant, const std::string& key) {
    try {
      scenario_from(head + "plant:\n" + plant, "bad.yaml");
      ADD_FAILURE() << "accepted: " << plant;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused("  rotor_lag_ms: [25]\n", "plant.rotor_lag_ms");
  refused("  rotor_lag_ms: [-1, 5]\n", "plant.rotor_lag_ms");
  refused("  command_delay_periods: -2\n", "plant.command_delay_periods");
  refused("  wind: 3\n", "wind");
  refused("  wrenches:\n    - {start_s: 1}\n", "plant.wrenches");
  refused("  random_vehicle: {body_mass: 2}\n", "plant.random_vehicle.body_mass");
}

TEST(PlantMismatch, ShippedHeldOutScenariosAndVehiclesLoad) {
  std::size_t scenarios = 0;
  for (const auto& e : std::filesystem::directory_iterator(kRoot + "/deploy/scenarios/held-out")) {
    const planning::Scenario sc = planning::load_scenario(e.path().string());
    EXPECT_FALSE(sc.goals.empty()) << e.path();
    EXPECT_TRUE(sc.noise.enabled) << e.path();
    ++scenarios;
  }
  EXPECT_GE(scenarios, 6u);
  const planning::Scenario wind =
      planning::load_scenario(kRoot + "/deploy/scenarios/held-out/wind-gust.yaml");
  EXPECT_EQ(wind.plant.wrenches.size(), 3u);
  std::size_t vehicles = 0;
  const model::VehicleParams nom = nominal();
  for (const auto& e : std::filesystem::directory_iterator(kRoot + "/deploy/config/vehicles")) {
    const model::VehicleParams v = model::load_vehicle_params(e.path().string());
    // Each differs from the nominal vehicle somewhere the model uses.
    const bool differs = v.body_mass != nom.body_mass || v.link1_mass != nom.link1_mass ||
                         v.body_inertia != nom.body_inertia || v.kf != nom.kf || v.km != nom.km;
    EXPECT_TRUE(differs) << e.path();
    ++vehicles;
  }
  EXPECT_EQ(vehicles, 5u);
}
