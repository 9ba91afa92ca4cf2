#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "amsys/model/actuators.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/model/faults.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/sensors.hpp"
#include "amsys/model/types.hpp"
#include "amsys/util/time.hpp"

namespace amsys::model {

struct PlantOptions {
  double dt = 1e-3;  // default step (1 kHz)
  int substeps = 1;  // RK4 steps per step(); the integration step is dt / substeps
  bool noise = true;
  std::optional<Vec8> noise_mean;  // unset: the vehicle file's values
  std::optional<Vec8> noise_std;
  std::uint64_t seed = 1;
  Vec8 q0 = (Vec8() << 0, 0, 1, 0, 0, 0, 0, 0).finished();  // level, arm hanging, z = 1 m
  Vec8 qd0 = Vec8::Zero();
  bool payload_attached = false;
};

// What the plant gives after each step (truth kept apart from the measurement).
struct PlantSample {
  double t = 0.0;             // s, = stamp_ns * 1e-9
  std::int64_t stamp_ns = 0;  // plant time
  std::uint64_t seq = 0;      // 0 for the initial state, then one per step
  Vec8 q_true = Vec8::Zero();
  Vec8 qd_true = Vec8::Zero();
  Vec8 q_measured = Vec8::Zero();
  Vec6 u_commanded = Vec6::Zero();  // as received (the last valid one if it was refused)
  Vec6 u_clipped = Vec6::Zero();    // after clipping to the physical limits
  Vec6 u_effective = Vec6::Zero();  // what the faulty actuators deliver (lambda_j F_j, ...)
  Vec8 tau = Vec8::Zero();          // generalized force B_true(q) u_clipped at the end of the step
  ActuatorGains gains;              // real actuator gains at the end of the step
  bool payload_attached = false;
  std::array<std::uint64_t, 6> clip_counts{};  // steps in which actuator j was clipped
  std::uint64_t rejected_commands = 0;         // commands with NaN or Inf, not applied
};

// The simulated vehicle: fixed-step RK4 of forward_dynamics with a zero-order hold on the
// command, real (possibly faulty) actuators, payload events and noisy measurement. Owns time.
// No heap allocation in step().
class PlantCore {
 public:
  explicit PlantCore(const VehicleParams& params, const PlantOptions& options = {});

  // Advances by dt (> 0) with u_command held; returns the new truth and measurement.
  // A command with a NaN or Inf is refused (counted) and the last valid command is held.
  const PlantSample& step(const Vec6& u_command, double dt);
  const PlantSample& step(const Vec6& u_command) { return step(u_command, options_.dt); }
  const PlantSample& last() const { return sample_; }

  // Faults act on the real actuators only (FaultSchedule semantics; times in plant time).
  void inject_fault(const FaultSpec& spec) { faults_.inject(spec); }
  void clear_fault(Actuator actuator) { faults_.clear(actuator); }
  void clear_all_faults() { faults_.clear_all(); }
  const FaultSchedule& faults() const { return faults_; }
  ActuatorGains gains_now() const { return faults_.gains_at(time()); }

  // Payload: a point mass at the end-effector point; q and q' stay continuous.
  void attach_payload() { attach_payload(params_.payload_mass); }
  void attach_payload(double mass_kg);
  void release_payload() { payload_ = false; }
  // The same at a given plant time (applied at the first integration step starting at or after it).
  void schedule_payload_attach(double t_s, double mass_kg);
  void schedule_payload_release(double t_s);
  bool payload_attached() const { return payload_; }
  double payload_mass() const { return params_.payload_mass; }

  double time() const { return util::plant_seconds(time_ns_); }
  std::int64_t time_ns() const { return time_ns_; }
  const VehicleParams& params() const { return params_; }
  const PlantOptions& options() const { return options_; }

  // Back to time 0 with the given state: counters, faults and pending events cleared, payload
  // as in the options, noise reseeded.
  void reset(const Vec8& q0, const Vec8& qd0 = Vec8::Zero());

 private:
  void apply_events(std::int64_t t_ns);
  void measure();

  VehicleParams params_;  // own copy; only payload_mass changes (attach_payload(mass))
  PlantOptions options_;
  FaultSchedule faults_;
  SensorNoise noise_;
  Vec8 q_;
  Vec8 qd_;
  bool payload_ = false;
  std::int64_t time_ns_ = 0;
  Vec6 last_valid_;
  std::optional<std::int64_t> attach_at_ns_;
  double attach_mass_ = 0.0;
  std::optional<std::int64_t> release_at_ns_;
  PlantSample sample_;
};

}  // namespace amsys::model
