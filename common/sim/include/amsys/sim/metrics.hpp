#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amsys/planning/scenario.hpp"
#include "amsys/sim/step_record.hpp"

namespace amsys::sim {

// The actuator limits of the paper's Table 1 that metrics.json judges commands against
// (limit_violation_steps): rotors [0, 6] N, joints ±0.7 and ±0.4 N·m. The one definition the
// simulator, the recorder and the realtime tests share.
inline Vec6 table1_u_min() {
  return (Vec6() << 0.0, 0.0, 0.0, 0.0, -0.7, -0.4).finished();
}
inline Vec6 table1_u_max() {
  return (Vec6() << 6.0, 6.0, 6.0, 6.0, 0.7, 0.4).finished();
}

// Error statistics over a time window. The end-effector error is ‖FK(true q) − FK(q_r)‖ with
// q_r = [ζ_r, θ = 0, φ = 0] (docs/control.md, "8. Scenario, matrix and figures"); the orientation
// error is the angle of R_eᵀ R_e,r.
struct ErrorStats {
  std::size_t samples = 0;
  double ee_rms_m = 0.0;
  double ee_max_m = 0.0;
  double rot_rms_rad = 0.0;
  double rot_max_rad = 0.0;
};

// A phase is the time between two consecutive scenario instants (goal start, goal end, event).
struct PhaseMetrics {
  std::string name;  // what opened it: "hover", "goal 1 move", "rotor1 -20%", …
  double t0_s = 0.0;
  double t1_s = 0.0;
  ErrorStats error;
};

// After an event: the time until the 0.5 s moving RMS of the end-effector error drops below a
// threshold and stays there until the next event or goal start (docs/control.md, "8. Scenario,
// matrix and figures"). nullopt: not back under it by then.
struct RecoveryMetrics {
  std::string event;
  double time_s = 0.0;
  double window_end_s = 0.0;
  double peak_moving_rms_m = 0.0;
  std::optional<double> under_1cm_s;
  std::optional<double> under_1p5cm_s;
};

// Per goal: the largest end-effector error from 3 s after the move ends to the next goal (or the
// end of the run).
struct GoalMetrics {
  double start_s = 0.0;
  double end_s = 0.0;
  double max_error_from_3s_after_m = 0.0;
};

struct Metrics {
  std::string scenario;
  std::uint64_t steps = 0;
  double period_s = 0.0;
  double simulated_s = 0.0;
  bool diverged = false;
  std::optional<double> diverged_at_s;
  std::string divergence_reason;

  ErrorStats overall;
  std::vector<PhaseMetrics> phases;
  std::vector<GoalMetrics> goals;
  std::vector<RecoveryMetrics> recoveries;
  Vec6 zeta_rms = Vec6::Zero();  // per axis ζ_true − ζ_r, [x y z ψ θ1 θ2]
  double max_abs_theta_rad = 0.0;
  double max_abs_phi_rad = 0.0;

  // Commands against the controller's limits (Table 1: rotors [0, 6] N, servos ±0.7 / ±0.4 N·m).
  Vec6 u_limit_min = Vec6::Zero();
  Vec6 u_limit_max = Vec6::Zero();
  Vec6 u_seen_min = Vec6::Zero();
  Vec6 u_seen_max = Vec6::Zero();
  std::array<std::uint64_t, 6> limit_violations{};  // steps with the command outside, per actuator
  std::uint64_t limit_violation_steps = 0;
  std::uint64_t guard_clip_steps = 0;  // controller's last guard changed the command
  std::uint64_t plant_clip_steps = 0;  // the plant clipped to its physical limits
  double guard_clip_fraction = 0.0;
  std::uint64_t steps_with_active_constraints = 0;
  int max_active_constraints = 0;
  double mean_qp_iterations = 0.0;
  int max_qp_iterations = 0;

  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
};

nlohmann::json to_json(const Metrics& m);
// Writes DIR/metrics.json: to_json(m) plus "run" (what was run: profile, seed, files, ...).
void write_metrics_json(const std::string& dir, const Metrics& m, const nlohmann::json& run);

// Accumulates a run step by step; no allocation per step (buffers sized from the scenario).
class MetricsAccumulator {
 public:
  struct Options {
    double divergence_angle_rad = 1.2;  // |θ| or |φ| beyond this: diverged
    double divergence_error_m = 5.0;    // end-effector error beyond this: diverged
    double recovery_window_s = 0.5;
    double limit_tolerance = 1e-9;
  };
  MetricsAccumulator(const planning::Scenario& scenario, const Vec6& u_min, const Vec6& u_max);
  MetricsAccumulator(const planning::Scenario& scenario, const Vec6& u_min, const Vec6& u_max,
                     const Options& options);

  // Adds step k (records in order, t = seq · period). Returns false once the run has diverged
  // (this record included): the caller stops.
  bool add(const StepRecord& r);
  bool diverged() const { return metrics_.diverged; }

  // Final numbers; `wall_time_s` gives the real-time factor.
  Metrics finish(double wall_time_s) const;

 private:
  struct Boundary {
    double t_s;
    std::string name;
    bool opens_recovery;  // an event (fault, repair, end of a temporary fault, payload)
    bool ends_recovery;   // event or goal start
  };
  planning::Scenario scenario_;
  Options options_;
  std::vector<Boundary> boundaries_;
  Metrics metrics_;
  std::vector<double> ee_error_;  // per step, for the moving RMS
  std::vector<double> phase_sq_ee_, phase_sq_rot_;
  Vec6 zeta_sq_ = Vec6::Zero();
  double sq_ee_ = 0.0, sq_rot_ = 0.0;
  double qp_iterations_sum_ = 0.0;
  std::size_t phase_ = 0;
};

}  // namespace amsys::sim
