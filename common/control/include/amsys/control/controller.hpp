#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>

#include "amsys/control/allocation.hpp"
#include "amsys/control/disturbance_observer.hpp"
#include "amsys/control/hildreth.hpp"
#include "amsys/control/laguerre_mpc.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/estimation/estimator.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

// The whole controller of the paper (Fig. 4) in one step: estimator, DOb inner loops (ζ and σ),
// per-axis constrained Laguerre MPC outer loops, attitude reference (eq. 16) and allocation
// (eq. 17), then a last-guard clip to the Table 1 limits.
//
// Pinocchio-style split: ControllerDesign is built once from a profile and the NOMINAL vehicle
// parameters and is never changed; Controller owns the per-step state and the output buffer.
// Drake-style ports: step(ControllerInput) -> const ControllerOutput&. No heap allocation in
// step().
namespace amsys::control {

struct ControllerInput {
  double t = 0.0;                                 // s, plant time of the measurement
  std::uint64_t measurement_seq = 0;              // echoed in the output
  model::Vec8 q_measured = model::Vec8::Zero();   // noisy q
  model::Vec6 zeta_ref = model::Vec6::Zero();     // ζ_r = [x y z ψ θ1 θ2]
  model::Vec6 zeta_ref_d = model::Vec6::Zero();   // ζ̇_r (used with feedforward)
  model::Vec6 zeta_ref_dd = model::Vec6::Zero();  // ζ̈_r (used with feedforward)
};

// The input for one step from a measurement and the reference at its time; `Reference` is any
// type with position, velocity and acceleration (planning::ZetaReference).
template <class Reference>
ControllerInput make_input(double t, std::uint64_t measurement_seq, const model::Vec8& q_measured,
                           const Reference& ref) {
  ControllerInput in;
  in.t = t;
  in.measurement_seq = measurement_seq;
  in.q_measured = q_measured;
  in.zeta_ref = ref.position;
  in.zeta_ref_d = ref.velocity;
  in.zeta_ref_dd = ref.acceleration;
  return in;
}

struct ControllerOutput {
  double t = 0.0;
  std::uint64_t measurement_seq = 0;
  model::Vec6 u = model::Vec6::Zero();            // command: after the last-guard clip
  model::Vec6 u_unclipped = model::Vec6::Zero();  // allocation output before the last guard
  model::Vec8 q_hat = model::Vec8::Zero();
  model::Vec8 qd_hat = model::Vec8::Zero();
  model::Vec8 tau_dis_hat = model::Vec8::Zero();  // DOb estimate, q order
  model::Vec8 qdd_des = model::Vec8::Zero();      // u_mpc per axis, q order
  // Generalized force request [f_x f_y f_z τ_ψ τ_θ τ_φ τ_θ1 τ_θ2] = Mn u_mpc + τ̂_dis.
  model::Vec8 tau_des = model::Vec8::Zero();
  double theta_ref = 0.0;  // eq. (16)
  double phi_ref = 0.0;
  int active_constraints = 0;  // Σ over the axis QPs of constraints with λ > 0
  int qp_iterations = 0;     // Σ Hildreth sweeps (0 when every unconstrained optimum was feasible)
  int constrained_axes = 0;  // axes whose QP had to act this step
  int qp_fallbacks = 0;      // axes whose QP did not converge (τ = 0 bound enforced exactly)
  bool clipped = false;      // the last guard changed u this step
  std::uint64_t clip_count = 0;  // steps with clipped == true since reset
  std::uint64_t step_count = 0;  // steps since reset
  // docs/control.md §9.5: the share of the yaw torque request the allocation applied, 1 full
  // (always without the profile's `degradation`), 0 heading given up (nothing of the request
  // left, or the yaw torque turned against it); and the steps with it < 1.
  double heading_authority = 1.0;
  std::uint64_t heading_degraded_count = 0;
  // The rotor request with the full yaw torque left the rotor limits this step (with the profile's
  // `degradation` only; what the last guard would otherwise have clipped).
  bool rotors_saturated = false;
};

// Run-time form of one axis's MPC (fixed capacity, no allocation when used).
struct AxisMpc {
  using EtaVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxLaguerreTerms, 1>;
  using EtaMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxLaguerreTerms,
                                  kMaxLaguerreTerms>;
  using EtaGain = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxLaguerreTerms, 3>;
  static constexpr int kMaxRows = 2 * kMaxConstraintInstants;
  using RowMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxLaguerreTerms>;
  using RowSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using RowGain = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxRows, 3>;

  using EtaGain4 = Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxLaguerreTerms, 4>;
  using RowGain4 = Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxRows, 4>;

  LaguerreMpcDesign design;  // the 3-state design of eq. (14)
  // With an actuator lag (lag_s > 0, docs/control.md §10.1): the 4-state design
  // x = [u_mpc; a; q̇; q] is the one used, and k_mpc4, eta_gain4, rows_gain4 hold its gains
  // (l0, omega_inv, rows, h are the same Laguerre network's).
  double lag_s = 0.0;
  int states = 3;
  LaggedMpcDesign lagged;
  Eigen::RowVector4d k_mpc4 = Eigen::RowVector4d::Zero();
  EtaGain4 eta_gain4;
  RowGain4 rows_gain4;
  Eigen::RowVector3d k_mpc = Eigen::RowVector3d::Zero();
  EtaVector l0;
  EtaMatrix omega_inv;
  EtaGain eta_gain;  // η0 = -Ω^-1 Ψ x̃
  int instants = 1;
  // Constraint rows: u(τ_j) - u_{k-1} = r_j η; rows [r_0..r_n-1; -r_0..-r_n-1].
  RowMatrix rows;
  RowSquare h;        // rows Ω^-1 rows^T
  RowGain rows_gain;  // rows η0 = rows_gain x̃

  AxisMpc() = default;
  AxisMpc(const LaguerreParams& params, double period_s, const ConstraintSettings& constraints,
          double lag_s = 0.0);
};

struct AxisSolve {
  double rate = 0.0;  // u̇_mpc
  QpResult qp;
  bool fallback = false;  // Hildreth did not converge: only the τ = 0 bound was enforced
};

class ControllerDesign {
 public:
  // `nominal` supplies only nominal quantities: masses, inertias, geometry, γ, Kτ. Throws
  // std::invalid_argument for a profile that cannot be designed.
  ControllerDesign(const ControllerProfile& profile, const model::VehicleParams& nominal);

  const ControllerProfile& profile() const { return profile_; }
  const model::VehicleParams& nominal_vehicle() const { return vehicle_; }
  const AxisMpc& axis(int q_index) const { return axes_[static_cast<std::size_t>(q_index)]; }
  const estimation::EstimatorConfig& estimator_config() const { return estimator_; }
  // diag M(q0) of the nominal vehicle at hover (arm hanging, no payload).
  const model::Vec8& rigid_body_inertia() const { return rigid_inertia_; }
  model::Vec8 nominal_inertia() const;  // Mn per axis
  model::Vec8 dob_bandwidth() const;    // g per axis

  // One axis's receding-horizon rate for the error x̃ = x - x_s and the bounds [lo, hi] on
  // u_mpc (bounded = false: unconstrained).
  AxisSolve solve_axis(int q_index, const Eigen::Vector3d& x_err, double u_prev, double lo,
                       double hi, bool bounded, HildrethWorkspace& work) const;
  // The same for an axis with the 4-state design, x̃ = [u_mpc; a; q̇; q] - x_s.
  AxisSolve solve_axis(int q_index, const Eigen::Vector4d& x_err, double u_prev, double lo,
                       double hi, bool bounded, HildrethWorkspace& work) const;

 private:
  ControllerProfile profile_;
  model::VehicleParams vehicle_;
  std::array<AxisMpc, kAxisCount> axes_;
  estimation::EstimatorConfig estimator_;
  model::Vec8 rigid_inertia_ = model::Vec8::Ones();
  HildrethOptions qp_options_;

  template <class XErr, class K, class EtaGain, class RowGain>
  AxisSolve solve(const AxisMpc& a, const XErr& x_err, const K& k, const EtaGain& eta_gain,
                  const RowGain& rows_gain, double u_prev, double lo, double hi, bool bounded,
                  HildrethWorkspace& work) const;
};

// Estimator configuration a profile implies for this vehicle (the estimator service uses it so
// that it runs the same filter as the controller's built-in one).
estimation::EstimatorConfig estimator_config(const ControllerProfile& profile,
                                             const model::VehicleParams& nominal);

// The bumpless start at rest at q0: the allocation that balances the nominal gravity there and
// the generalized force it produces (Controller::reset, and the estimator service).
struct StartState {
  model::Vec8 q0 = model::Vec8::Zero();
  model::Vec6 u = model::Vec6::Zero();
  model::Vec8 tau = model::Vec8::Zero();
};
StartState start_state(const ControllerDesign& design, const model::Vec8& q0);

class Controller {
 public:
  Controller(const ControllerProfile& profile, const model::VehicleParams& nominal);
  explicit Controller(std::shared_ptr<const ControllerDesign> design);

  // Bumpless start at rest at q0: DOb and estimator hold the gravity force of the nominal
  // vehicle (no payload), the command is the matching allocation (hover inputs at level).
  void reset(const model::Vec8& q0);
  // One control period. The first call after construction resets at the measurement.
  const ControllerOutput& step(const ControllerInput& in);
  // The same with the state estimate computed outside (the estimator service): the built-in
  // estimator is not run. The first call still resets at in.q_measured.
  const ControllerOutput& step(const ControllerInput& in,
                               const estimation::StateEstimate& estimate);

  const ControllerOutput& output() const { return out_; }
  const ControllerDesign& design() const { return *design_; }
  std::shared_ptr<const ControllerDesign> shared_design() const { return design_; }
  const estimation::Estimator& estimator() const { return estimator_; }
  const DisturbanceObserver& disturbance_observer() const { return dob_; }
  bool initialized() const { return initialized_; }

 private:
  const ControllerOutput& step_from(const ControllerInput& in,
                                    const estimation::StateEstimate* external);

  std::shared_ptr<const ControllerDesign> design_;
  estimation::Estimator estimator_;
  DisturbanceObserver dob_;
  model::Vec8 u_mpc_ = model::Vec8::Zero();            // u_mpc of the last step (MPC state)
  model::Vec8 tau_applied_ = model::Vec8::Zero();      // nominal B(q̂) u_applied of the last step
  std::array<HildrethWorkspace, kAxisCount> qp_work_;  // per axis: warm-started multipliers
  // The actuator model of the profile (docs/control.md §10; unused when it has none): the
  // lagged command per actuator, its delay line, the modelled acceleration per axis and its line.
  bool actuator_model_ = false;
  int delay_ = 0;
  int line_head_ = 0;
  model::Vec6 lag_factor_ = model::Vec6::Ones();       // 1 - e^{-Ts/T} per actuator
  model::Vec8 axis_lag_factor_ = model::Vec8::Ones();  // the same per axis
  model::Vec6 u_lagged_ = model::Vec6::Zero();
  model::Vec8 a_model_ = model::Vec8::Zero();
  std::array<model::Vec6, kMaxLoopDelayPeriods> u_line_{};
  std::array<model::Vec8, kMaxLoopDelayPeriods> a_line_{};
  model::Vec8 q_pred_ = model::Vec8::Zero();
  model::Vec8 qd_pred_ = model::Vec8::Zero();
  // docs/control.md §9.5: the heading authority of the last step and the yaw torque applied.
  double heading_authority_ = 1.0;
  double yaw_applied_ = 0.0;
  int saturated_steps_ = 0;  // steps in a row with the rotor request outside the rotor limits
  ControllerOutput out_;
  bool initialized_ = false;
};

}  // namespace amsys::control
