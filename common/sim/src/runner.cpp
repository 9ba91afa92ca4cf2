#include "amsys/sim/runner.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "amsys/model/kinematics.hpp"
#include "amsys/planning/kinematics.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/util/errors.hpp"

namespace amsys::sim {

namespace {

// The scenario as run: the events the options drop are gone, so phases and recoveries are only
// those of events that happen.
planning::Scenario effective_scenario(const planning::Scenario& sc, const RunOptions& o) {
  planning::Scenario out = sc;
  out.events.clear();
  for (const planning::ScenarioEvent& e : sc.events) {
    const bool fault =
        e.type == planning::EventType::kFault || e.type == planning::EventType::kFaultClear;
    if ((fault && !o.faults) || (!fault && !o.payload)) continue;
    out.events.push_back(e);
  }
  if (!o.noise) out.noise.enabled = false;
  return out;
}

std::shared_ptr<const control::ControllerDesign> design_for(
    const planning::Scenario& sc, const model::VehicleParams& vehicle,
    const control::ControllerProfile& profile) {
  if (std::abs(profile.period_s - sc.control_period_s()) > 1e-12) {
    throw ConfigError(sc.file + ": key 'control_rate_hz': the scenario runs at " +
                      std::to_string(sc.control_rate_hz) + " Hz but profile '" + profile.name +
                      "' is designed for a period of " + std::to_string(profile.period_s) + " s");
  }
  return std::make_shared<const control::ControllerDesign>(profile, vehicle);
}

model::PlantOptions plant_options_for(const planning::Scenario& scenario, const RunOptions& options,
                                      std::uint64_t seed) {
  model::PlantOptions p = runtime::plant_options(&scenario, scenario.control_rate_hz, seed,
                                                 options.noise, options.plant_substeps);
  runtime::apply_overrides(options.plant_overrides, p);
  return p;
}

}  // namespace

Vec6 ScenarioRunner::controller_u_min() {
  return table1_u_min();
}

Vec6 ScenarioRunner::controller_u_max() {
  return table1_u_max();
}

ScenarioRunner::ScenarioRunner(const planning::Scenario& scenario,
                               const model::VehicleParams& vehicle,
                               const control::ControllerProfile& profile, const RunOptions& options)
    : scenario_(effective_scenario(scenario, options)),
      vehicle_(vehicle),
      options_(options),
      seed_(options.seed.value_or(scenario.seed)),
      design_(design_for(scenario, vehicle, profile)),
      planner_(vehicle, scenario.initial_zeta),
      plant_(vehicle, runtime::plant_vehicle(vehicle, &scenario, options.plant_vehicle, seed_),
             plant_options_for(scenario, options, seed_), runtime::FailsafeOptions{}),
      estimator_(design_, true),
      controller_(design_, 1 + static_cast<std::uint32_t>(scenario.goals.size())),
      metrics_(scenario_, controller_u_min(), controller_u_max()) {
  dt_ = scenario.control_period_s();
  steps_ = static_cast<std::uint64_t>(std::llround(scenario.duration_s / dt_));
  // The schedule as the supervisor publishes it, taken as the planner and the plant take it.
  const runtime::Schedule schedule =
      runtime::scenario_schedule(scenario_, options.faults, options.payload);
  for (const msg::TrajectorySegment& s : planner_.plan()) controller_.on_segment(s);
  for (std::size_t i = 0; i < schedule.goals.size(); ++i) {
    std::string why;
    const auto plan = planner_.on_goal(schedule.goals[i], why);
    if (plan.empty()) {
      throw ConfigError(scenario.file + ": key 'goals[" + std::to_string(i) + "]': " + why);
    }
    for (const msg::TrajectorySegment& s : plan) controller_.on_segment(s);
  }
  for (std::size_t i = 0; i < schedule.faults.size(); ++i) {
    if (!plant_.on_fault(schedule.faults[i])) {
      throw ConfigError(scenario.file + ": fault command " + std::to_string(i + 1) +
                        " of the schedule: the plant refuses it");
    }
  }
  for (const msg::PayloadEvent& p : schedule.payloads) {
    if (!plant_.on_payload(p)) {
      throw ConfigError(scenario.file + ": payload event: the plant refuses its mass");
    }
  }
  if (!options.out_dir.empty()) {
    recorder_ = std::make_unique<SignalRecorder>(options.out_dir, options.csv_decimation);
  }
  run_info_ = {{"scenario", scenario.name},
               {"scenario_file", scenario.file},
               {"profile", profile.name},
               {"seed", seed_},
               {"noise", options.noise && scenario.noise.enabled},
               {"faults", options.faults},
               {"payload", options.payload},
               {"control_rate_hz", scenario.control_rate_hz},
               {"plant_substeps", std::max(1, options.plant_substeps)},
               {"csv_decimation", options.csv_decimation}};
}

bool ScenarioRunner::done() const {
  return diverged_ || k_ >= steps_;
}

bool ScenarioRunner::step() {
  if (done()) return false;
  // The order of the distributed lockstep loop: measurement k -> estimator -> controller ->
  // command k -> estimator and plant -> the plant steps to k + 1.
  const model::PlantSample& y = plant_.last();
  const msg::Measurement meas = runtime::measurement_message(y);
  const msg::StateEstimate* est = estimator_.on_measurement(meas);
  const runtime::ControllerService::Answer answer =
      est ? controller_.on_estimate(*est) : runtime::ControllerService::Answer{};
  if (answer.command == nullptr) {
    throw std::logic_error("amsys-sim: the loop did not answer measurement " +
                           std::to_string(y.seq));
  }
  estimator_.on_command(*answer.command);
  if (plant_.on_command(*answer.command, true) != runtime::PlantNode::CommandVerdict::accepted) {
    throw std::logic_error("amsys-sim: the plant refused the command answering measurement " +
                           std::to_string(y.seq));
  }
  record_step(y, *est);

  // The plant answers with measurement k + 1; its clip counters say whether it clipped u_k.
  const std::uint64_t clips_before = plant_.clip_count();
  plant_.step(plant_.plant().time(), false);
  const std::uint64_t clips_after = plant_.clip_count();
  record_.plant_clipped = clips_after != clips_before;
  record_.plant_clip_count = clips_after;

  if (recorder_) recorder_->record(record_);
  ++k_;
  if (!metrics_.add(record_)) diverged_ = true;
  if (options_.progress && (k_ % std::max<std::uint64_t>(1, steps_ / 100) == 0 || done())) {
    options_.progress(static_cast<double>(k_) / static_cast<double>(steps_));
  }
  return !done();
}

void ScenarioRunner::record_step(const model::PlantSample& y, const msg::StateEstimate& est) {
  const control::ControllerOutput& out = controller_.output();
  const planning::ZetaReference& ref = controller_.reference();  // sampled at t_k = y.t
  StepRecord& r = record_;
  r.seq = y.seq;
  r.t_s = y.t;
  r.q = y.q_true;
  r.qd = y.qd_true;
  const model::Pose ee = model::end_effector_pose(plant_.vehicle(), y.q_true);  // the real arm
  r.ee_position = ee.position;
  r.ee_rotation = ee.rotation;
  r.payload_kg = y.payload_attached ? plant_.plant().payload_mass() : 0.0;
  r.q_measured = y.q_measured;
  r.q_hat = runtime::to_vector<8>(est.q);
  r.qd_hat = runtime::to_vector<8>(est.qd);
  r.reference = ref;
  r.theta_ref = out.theta_ref;
  r.phi_ref = out.phi_ref;
  const model::Pose ee_ref = model::end_effector_pose(vehicle_, runtime::q_of_zeta(ref.position));
  r.ee_ref_position = ee_ref.position;
  r.ee_ref_rotation = ee_ref.rotation;
  r.ee_position_error_m = (ee.position - ee_ref.position).norm();
  r.ee_orientation_error_rad = planning::rotation_angle_between(ee.rotation, ee_ref.rotation);
  r.u = out.u;
  r.u_unclipped = out.u_unclipped;
  r.guard_clipped = out.clipped;
  r.tau_dis_hat = out.tau_dis_hat;
  r.qdd_des = out.qdd_des;
  r.tau_des = out.tau_des;
  for (int j = 0; j < 4; ++j) {
    r.actuator_efficiency[j] = y.gains.thrust_efficiency[j];
    r.drag_ratio_gain[j] = y.gains.drag_ratio_gain[j];
  }
  r.actuator_efficiency[4] = y.gains.torque_efficiency[0];
  r.actuator_efficiency[5] = y.gains.torque_efficiency[1];
  r.active_constraints = out.active_constraints;
  r.qp_iterations = out.qp_iterations;
  r.guard_clip_count = out.clip_count;
}

Metrics ScenarioRunner::run() {
  const auto start = std::chrono::steady_clock::now();
  while (step()) {
  }
  if (recorder_) recorder_->close();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Metrics m = metrics_.finish(wall);
  if (!options_.out_dir.empty()) write_metrics_json(options_.out_dir, m, run_info_);
  return m;
}

}  // namespace amsys::sim
