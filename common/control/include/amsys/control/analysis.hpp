#pragma once

#include <Eigen/Core>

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

}  // namespace amsys::control
