#include "amsys/sim/runner.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "amsys/model/kinematics.hpp"
#include "amsys/planning/kinematics.hpp"
#include "amsys/util/errors.hpp"

namespace amsys::sim {

namespace {

model::Vec8 q_of_zeta(const Vec6& zeta) {
  model::Vec8 q;
  q << zeta[0], zeta[1], zeta[2], zeta[3], 0.0, 0.0, zeta[4], zeta[5];
  return q;
}

model::PlantOptions plant_options(const planning::Scenario& sc, const RunOptions& o,
                                  std::uint64_t seed) {
  model::PlantOptions p;
  p.dt = sc.control_period_s();
  p.substeps = std::max(1, o.plant_substeps);
  p.noise = o.noise && sc.noise.enabled;
  p.noise_mean = model::Vec8::Constant(sc.noise.mean);
  p.noise_std = model::Vec8::Constant(sc.noise.stddev);
  p.seed = seed;
  p.q0 = q_of_zeta(sc.initial_zeta);
  p.qd0 = model::Vec8::Zero();
  p.payload_attached = false;
  return p;
}

planning::Planner make_planner(const planning::Scenario& sc, const planning::ArmGeometry& arm) {
  planning::Planner planner(arm, 0.0, sc.initial_zeta);
  for (std::size_t i = 0; i < sc.goals.size(); ++i) {
    try {
      planner.plan(sc.goals[i]);
    } catch (const planning::PlanningError& e) {
      throw ConfigError(sc.file + ": key 'goals[" + std::to_string(i) + "]': " + e.what());
    }
  }
  return planner;
}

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

}  // namespace

planning::ArmGeometry arm_geometry(const model::VehicleParams& params) {
  const planning::ArmGeometry arm{params.d0, params.L1, params.L2};
  // The closed form holds only for the CONTROL.md §3 topology: compare with the model's FK.
  const double probes[3][2] = {{0.0, 0.0}, {0.4, -0.7}, {-0.9, 1.3}};
  for (const auto& pr : probes) {
    Vec6 zeta;
    zeta << 0.1, -0.2, 1.0, 0.5, pr[0], pr[1];
    const model::Pose m = model::end_effector_pose(params, q_of_zeta(zeta));
    const planning::EndEffectorPose p = planning::hover_end_effector_pose(arm, zeta);
    if ((m.position - p.position).norm() > 1e-9 || (m.rotation - p.rotation).norm() > 1e-9) {
      throw ConfigError(params.source +
                        ": the arm's DH table is not the topology of the closed-form IK "
                        "(CONTROL.md §3); the planner cannot invert it");
    }
  }
  return arm;
}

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
      planner_(make_planner(scenario, arm_geometry(vehicle))),
      plant_(vehicle, plant_options(scenario, options, seed_)),
      controller_(profile, vehicle),
      metrics_(scenario_, controller_u_min(), controller_u_max()) {
  dt_ = scenario.control_period_s();
  steps_ = static_cast<std::uint64_t>(std::llround(scenario.duration_s / dt_));
  if (std::abs(profile.period_s - dt_) > 1e-12) {
    throw ConfigError(scenario.file + ": key 'control_rate_hz': the scenario runs at " +
                      std::to_string(scenario.control_rate_hz) + " Hz but profile '" +
                      profile.name + "' is designed for a period of " +
                      std::to_string(profile.period_s) + " s");
  }
  for (const planning::ScenarioEvent& e : scenario_.events) {
    switch (e.type) {
      case planning::EventType::kPayloadAttach:
        plant_.schedule_payload_attach(e.time_s, e.payload_kg);
        break;
      case planning::EventType::kPayloadRelease:
        plant_.schedule_payload_release(e.time_s);
        break;
      case planning::EventType::kFault: {
        model::FaultSpec f;
        f.actuator = static_cast<model::Actuator>(e.fault.actuator);
        f.loss = e.fault.loss;
        f.drag_ratio_gain = e.fault.drag_ratio_gain;
        f.start_s = e.time_s;
        f.ramp_s = e.fault.ramp_s;
        f.duration_s = std::isfinite(e.fault.duration_s) ? e.fault.duration_s : 0.0;
        try {
          plant_.inject_fault(f);
        } catch (const std::invalid_argument& err) {
          throw ConfigError(scenario.file + ": fault '" + e.label + "': " + err.what());
        }
      } break;
      case planning::EventType::kFaultClear:
        clears_.push_back(e);
        break;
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
  const model::PlantSample& y = plant_.last();
  const double t = y.t;
  // A fault_clear is a plant-time event too: applied before the step that starts at or after it.
  while (next_clear_ < clears_.size() && clears_[next_clear_].time_s <= t + 1e-12) {
    const int a = clears_[next_clear_].clear_actuator;
    if (a < 0) {
      plant_.clear_all_faults();
    } else {
      plant_.clear_fault(static_cast<model::Actuator>(a));
    }
    ++next_clear_;
  }
  const planning::ZetaReference ref = planner_.sample(t);
  const control::ControllerOutput& out =
      controller_.step(control::make_input(t, y.seq, y.q_measured, ref));

  StepRecord& r = record_;
  r.seq = y.seq;
  r.t_s = t;
  r.q = y.q_true;
  r.qd = y.qd_true;
  const model::Pose ee = model::end_effector_pose(vehicle_, y.q_true);
  r.ee_position = ee.position;
  r.ee_rotation = ee.rotation;
  r.payload_kg = y.payload_attached ? plant_.payload_mass() : 0.0;
  r.q_measured = y.q_measured;
  r.q_hat = out.q_hat;
  r.qd_hat = out.qd_hat;
  r.reference = ref;
  r.theta_ref = out.theta_ref;
  r.phi_ref = out.phi_ref;
  const model::Pose ee_ref = model::end_effector_pose(vehicle_, q_of_zeta(ref.position));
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

  // The plant answers with measurement k + 1; its clip counters say whether it clipped u_k.
  std::uint64_t clips_before = 0;
  for (std::uint64_t c : y.clip_counts) clips_before += c;
  const model::PlantSample& next = plant_.step(out.u, dt_);
  std::uint64_t clips_after = 0;
  for (std::uint64_t c : next.clip_counts) clips_after += c;
  r.plant_clipped = clips_after != clips_before;
  r.plant_clip_count = clips_after;

  if (recorder_) recorder_->record(r);
  ++k_;
  if (!metrics_.add(r)) diverged_ = true;
  if (options_.progress && (k_ % std::max<std::uint64_t>(1, steps_ / 100) == 0 || done())) {
    options_.progress(static_cast<double>(k_) / static_cast<double>(steps_));
  }
  return !done();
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
