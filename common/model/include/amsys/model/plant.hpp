#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "amsys/model/actuators.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/model/faults.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/sensors.hpp"
#include "amsys/model/types.hpp"
#include "amsys/util/time.hpp"

namespace amsys::model {

// First-order lags of the real actuators (docs/model.md §16.1): each actuator's output y follows
// its clipped command u as dy/dt = (u - y) / tau, exact per step. A rotor has one time constant
// while its thrust rises and another while it falls (spin-up and braking differ); 0 = no lag.
struct ActuatorLag {
  double rotor_up_s = 0.0;
  double rotor_down_s = 0.0;
  double servo_s = 0.0;
  bool any() const { return rotor_up_s > 0.0 || rotor_down_s > 0.0 || servo_s > 0.0; }
};

// An external force and torque on the body (wind, a tether, contact; docs/model.md §16.3): the
// force in the world frame at the body's centre of mass, the torque about the body axes. Its
// size follows a trapezoid in plant time with 1 - cos ramps: 0 before start_s, up over rise_s,
// full for hold_s, down over fall_s (rise_s = fall_s = 0 and hold_s = infinity: a step).
struct ExternalWrench {
  double start_s = 0.0;
  double rise_s = 0.0;
  double hold_s = std::numeric_limits<double>::infinity();
  double fall_s = 0.0;
  Vec3 force_world = Vec3::Zero();  // N
  Vec3 torque_body = Vec3::Zero();  // N m, about x_b, y_b, z_b
  double shape(double t_s) const;   // 0..1
};

// The generalized force of a wrench on q: [f_world; Q_b(q)^T m_body; 0, 0] (rows x, y, z, then
// psi, theta, phi as the rotors' moments enter, docs/model.md §7.2).
Vec8 wrench_generalized_force(const Vec8& q, const Vec3& force_world, const Vec3& torque_body);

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
  // Unmodelled dynamics, all off by default (docs/model.md §16).
  ActuatorLag lag;
  int sensor_delay_steps = 0;   // the measurement of step k is the sensor's sample of step k - N
  int command_delay_steps = 0;  // a command given at step k acts from step k + N
  // Rotor j makes thrust_scale[j] times the thrust it is asked for: its ESC turns a thrust into
  // a speed with the controller's Kf, not the rotor's own (worn propellers: Kf_true / Kf_nominal).
  std::array<double, 4> thrust_scale{1.0, 1.0, 1.0, 1.0};
  std::vector<ExternalWrench> wrenches;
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
  Vec6 u_clipped = Vec6::Zero();    // what the actuators deliver before faults: the command
                                    // clipped to the physical limits, delayed and lagged when the
                                    // options say so
  Vec6 u_effective = Vec6::Zero();  // what the faulty actuators deliver (lambda_j F_j, ...)
  Vec8 tau = Vec8::Zero();          // generalized force B_true(q) u_clipped at the end of the step
  Vec8 tau_ext = Vec8::Zero();      // generalized force of the external wrenches at the end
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
  Vec6 actuate(const Vec6& u_clipped, double dt);
  Vec8 external_force(const Vec8& q, double t_s) const;
  // The external wrenches' sum at plant time t_s: world force, body torque.
  void wrench_sum(double t_s, Vec3& force_world, Vec3& torque_body) const;

  // Delay lines (sized once, no allocation in step()).
  std::vector<Vec6> command_line_;
  std::size_t command_head_ = 0;
  std::vector<Vec8> sensor_line_;
  std::size_t sensor_head_ = 0;
  bool sensor_primed_ = false;
  Vec6 actuator_state_ = Vec6::Zero();  // lagged actuator outputs

  VehicleParams params_;         // own copy; only payload_mass changes (attach_payload(mass))
  DynamicsConstants constants_;  // of params_, remade with it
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
