#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/plant.hpp"
#include "amsys/planning/planner.hpp"
#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/controller_node.hpp"
#include "amsys/runtime/estimator_node.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/runtime/plant_node.hpp"
#include "amsys/sim/metrics.hpp"
#include "amsys/sim/signals.hpp"
#include "amsys/sim/step_record.hpp"

namespace amsys::sim {

struct RunOptions {
  std::optional<std::uint64_t> seed;  // unset: the scenario's
  bool noise = true;                  // false: no sensor noise at all
  bool faults = true;                 // false: drop fault and fault_clear events (payload stays)
  bool payload = true;                // false: drop payload events
  int plant_substeps = 1;             // RK4 steps per control period
  std::string plant_vehicle;          // the plant's own vehicle file (else the scenario's, else
                                      // the nominal one the controller is given)
  runtime::PlantEffectOverrides plant_overrides;  // --rotor-lag, --loop-delay
  std::string out_dir;                            // empty: no CSV files
  int csv_decimation = 10;  // one CSV row every N steps (metrics use every step)
  // Called about every 1 % of the run with the fraction done (0…1).
  std::function<void(double)> progress;
};

// The whole closed loop in one process: the nodes the services run (amsys/runtime/), connected
// in process in the order of the distributed lockstep mode (docs/architecture.md, "One diagram:
// services and amsys-sim"). The scenario's schedule goes to the planner and the plant as the
// supervisor publishes it; the planner's plans reach the controller as segment messages. At step
// k the plant's measurement k (plant time t_k = k / rate) goes to the estimator, its estimate to
// the controller, whose command goes to the estimator and the plant, which holds it over
// [t_k, t_k+1]. Deterministic for a seed; equal to the services in lockstep by construction.
class ScenarioRunner {
 public:
  ScenarioRunner(const planning::Scenario& scenario, const model::VehicleParams& vehicle,
                 const control::ControllerProfile& profile, const RunOptions& options);

  // One control step; false when the run is over (all steps done, or diverged).
  bool step();
  // Runs to the end; returns the metrics (wall time measured around the loop) and, with
  // out_dir set, writes the CSV files and metrics.json there.
  Metrics run();

  bool done() const;
  std::uint64_t steps_done() const { return k_; }
  std::uint64_t steps_total() const { return steps_; }
  const StepRecord& last_record() const { return record_; }
  const MetricsAccumulator& metrics() const { return metrics_; }
  const planning::Planner& planner() const { return planner_.planner(); }
  const runtime::PlantNode& plant_node() const { return plant_; }
  const model::PlantCore& plant() const { return plant_.plant(); }
  const control::Controller& controller() const { return controller_.controller(); }
  const planning::Scenario& scenario() const { return scenario_; }
  std::uint64_t seed() const { return seed_; }
  // Goes into metrics.json as "run" (profile, seed, noise, faults, scenario; add file names).
  nlohmann::json& run_info() { return run_info_; }

  // The limits the command is judged against: the controller's (Table 1).
  static Vec6 controller_u_min();
  static Vec6 controller_u_max();

 private:
  void record_step(const model::PlantSample& y, const msg::StateEstimate& est);

  planning::Scenario scenario_;
  model::VehicleParams vehicle_;
  RunOptions options_;
  std::uint64_t seed_;
  std::shared_ptr<const control::ControllerDesign> design_;
  runtime::PlannerService planner_;
  runtime::PlantNode plant_;
  runtime::EstimatorService estimator_;
  runtime::ControllerService controller_;
  MetricsAccumulator metrics_;
  std::unique_ptr<SignalRecorder> recorder_;
  std::uint64_t steps_ = 0;
  std::uint64_t k_ = 0;
  double dt_ = 1e-3;
  bool diverged_ = false;
  StepRecord record_;
  nlohmann::json run_info_;
};

}  // namespace amsys::sim
