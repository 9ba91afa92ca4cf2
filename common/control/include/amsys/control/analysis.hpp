#pragma once

#include <Eigen/Core>
#include <complex>

#include "amsys/control/controller.hpp"

// Linear analyses of a controller design at hover (for amsys-design and docs/control.md). Exact
// velocity, no noise, continuous time; the true inertias are the nominal vehicle's rigid-body
// diag M(q0), which is what makes Mn ≠ M visible (docs/control.md §2.2).
namespace amsys::control {

// One axis closed through its DOb and MPC, states [q, q̇, z_DOb, u_mpc]:
//   M q̈ = Mn u + τ̂,  τ̂ = z - Mn g q̇,  ż = g (-z + τ + Mn g q̇),  u̇ = -K_mpc [u; q̇; q - r].
Eigen::Matrix4d axis_loop_matrix(double true_inertia, double nominal_inertia, double dob_bandwidth,
                                 const Eigen::RowVector3d& k_mpc);

// The x-θ (position_axis = kX) or y-φ (kY) cascade of Fig. 4 at hover, 8 states
// [p, ṗ, z_p, u_p, σ, σ̇, z_σ, u_σ]: the position loop's force request sets σ_r through eq. (16)
// (σ_r = f / (m g)), the attitude loop tracks it, and the horizontal force m g σ moves p and
// feeds the position DOb (the force actually produced, docs/control.md §2.2).
Eigen::Matrix<double, 8, 8> cascade_matrix(const ControllerDesign& design, int position_axis);

Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& m);

// Stability margins of a loop broken at its actuator input (docs/control.md §9.2): the open loop
// from the force the plant receives to the force the controller commands, as the negative-feedback
// return ratio L(jω). The gain margin at the phase crossover (|1 / L| where arg L = -180°), the
// phase margin at the gain crossover (|L| = 1), and the delay margin: the smallest pure delay that
// closes the loop unstable, min over gain crossovers of phase margin / ω. Infinite values are
// reported as +inf (no crossover in 1e-3..1e5 rad/s).
struct LoopMargins {
  double gain_margin_db = 0.0;
  double phase_crossover_rad_s = 0.0;
  double phase_margin_deg = 0.0;
  double gain_crossover_rad_s = 0.0;
  double delay_margin_s = 0.0;
  // The smallest phase margin over all gain crossovers and where (a loop with several
  // crossovers, the cascade, can have its smallest phase margin at another one than its
  // smallest delay margin).
  double min_phase_margin_deg = 0.0;
  double min_phase_crossover_rad_s = 0.0;
};
// `closed` is a closed-loop matrix in which state `velocity` obeys inertia * v̇ = τ, with τ the
// controller's command expressed in the states (axis_loop_matrix: velocity 1; cascade_matrix: the
// attitude rate, 5): the loop is broken there.
LoopMargins loop_margins(const Eigen::MatrixXd& closed, int velocity, double inertia);

// One axis at hover with an actuator lag and a loop delay on both sides (docs/control.md §10.3):
// what the plant has (plant_*) and what the controller assumes (model_*). Plant M q̈ = w, the
// force w reaching it is the command τ lagged by plant_lag_s and delayed by plant_delay_s
// (sensor and command delays add up in the loop). Controller (exact velocity of the delayed
// measurement): a_m = u/(T_m s + 1) the modelled acceleration; the predictor
// q_p = q_m + θ q̇_m + ∫ over the last θ = model_delay_s of a_m, q̇_p likewise; the MPC
// u̇ = -K [u; (a_m;) q̇_p; q_p] (K of 3 or 4 states); the DOb fed with the command through the
// same lag and delay, τ̂ = Q (e^{-sθ} τ/(T_m s + 1) + Mn g q̇_m) - Mn g q̇_m; τ = Mn u + τ̂.
// All zero and a 3-state K: the loop of axis_loop_matrix.
struct AxisLoopSpec {
  double inertia = 1.0;          // M, the plant's
  double nominal_inertia = 1.0;  // Mn
  double dob_bandwidth = 1.0;    // g
  Eigen::RowVectorXd k_mpc;      // 3 or 4 entries
  double model_lag_s = 0.0;
  double model_delay_s = 0.0;
  double plant_lag_s = 0.0;
  double plant_delay_s = 0.0;
  // The profile's Kalman filter of this axis (null: exact velocity, q̂ = q_m, q̇̂ = s q_m). Fed
  // with the measurement and the force the DOb gets; its steady-state form at z = e^{jωTs}.
  const estimation::KalmanAxis* kalman = nullptr;
  double period_s = 1e-3;
};
// The return ratio L(jω) broken at the plant's force input (negative-feedback sign).
std::complex<double> axis_return_ratio(const AxisLoopSpec& spec, double w_rad_s);
// Margins of that loop; the delay margin is the delay the loop tolerates beyond plant_delay_s.
LoopMargins axis_margins(const AxisLoopSpec& spec);

// The x-θ (y-φ) cascade with the same actuator and delay, broken at the attitude torque: the
// position axis (its `inertia` the vehicle's mass, its estimator and DOb fed with the horizontal
// force weight·σ the measured attitude makes, its MPC with its own model lag) sets σ_r = τ_p /
// weight through eq. (16); the attitude axis tracks it (its plant_* are the plant's).
std::complex<double> cascade_return_ratio(const AxisLoopSpec& position,
                                          const AxisLoopSpec& attitude, double weight,
                                          double w_rad_s);
LoopMargins cascade_margins(const AxisLoopSpec& position, const AxisLoopSpec& attitude,
                            double weight);
// The same cascade broken at the attitude reference σ_r: the position loop's own margins around
// the closed attitude loop.
std::complex<double> cascade_outer_return_ratio(const AxisLoopSpec& position,
                                                const AxisLoopSpec& attitude, double weight,
                                                double w_rad_s);
LoopMargins cascade_outer_margins(const AxisLoopSpec& position, const AxisLoopSpec& attitude,
                                  double weight);

}  // namespace amsys::control
