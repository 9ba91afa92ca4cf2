#pragma once

#include <Eigen/Core>

#include "amsys/control/profile.hpp"
#include "amsys/model/types.hpp"

// Attitude reference (paper eq. 16) and allocation (paper eq. 17) with B6 = B(3:8, 1:6) of the
// NOMINAL input matrix (docs/control.md §2.5). The controller never sees the plant's faulty gains.
namespace amsys::control {

struct AttitudeReference {
  double theta = 0.0;  // pitch reference θ_r, rad
  double phi = 0.0;    // roll reference φ_r, rad
};

// eq. (16): [θ_r; φ_r] = (1/f_z) [cψ sψ; sψ -cψ] [f_x; f_y] (small angle), or the exact inversion
// θ_r = atan2(cψ f_x + sψ f_y, f_z), φ_r = asin((sψ f_x - cψ f_y)/‖f‖).
AttitudeReference attitude_reference(double fx, double fy, double fz, double psi,
                                     AttitudeReferenceMode mode);

// The two blocks of B6: rows (z, ψ, θ, φ) x rotors, and rows (θ1, θ2) x servos. B6 is block
// diagonal by construction of N (eq. 6): thrusts never act on the joint rows, servos never on
// the body rows (their reaction is in the Lagrangian model).
struct Allocation {
  Eigen::Matrix4d rotor_block;    // B6(1:4, 1:4)
  Eigen::Matrix4d rotor_inverse;  // its inverse: F = rotor_inverse [f_z; τ_ψ; τ_θ; τ_φ]
  Eigen::Vector2d servo_gain;     // B6(5,5), B6(6,6) = Kτ1, Kτ2
};

// From the nominal B(q) (8 x 6) at the estimated attitude.
Allocation make_allocation(const model::Mat86& b);

// eq. (17) with the index typo corrected: u = B6^-1 [τ(z); τ(ψ); τ(θ); τ(φ); τ(θ1); τ(θ2)],
// the generalized force request given in q order (entries x and y are not used: they act through
// the attitude reference).
model::Vec6 allocate(const Allocation& a, const model::Vec8& tau_request);

// Past the feasibility boundary (docs/control.md §9.5), heading gives way first. For the rotor
// request w = [f_z; τ_ψ; τ_θ; τ_φ], with f_z, τ_θ and τ_φ kept as asked: the yaw torque τ' that
// puts the rotor forces A [f_z; τ'; τ_θ; τ_φ] in [f_min, f_max] nearest to cap τ_ψ (cap in
// [0, 1], the heading authority allowed this step); when no τ' fits, the one that least exceeds
// the limits (max over the rotors). `authority` = 1 - |τ' - τ_ψ| / max(|τ_ψ|, |τ'|) in [0, 1]:
// 1 when τ' = τ_ψ, 0 when nothing of the request is left or τ' opposes it.
struct HeadingChoice {
  double yaw_torque = 0.0;
  double authority = 1.0;
};
HeadingChoice choose_yaw_torque(const Allocation& a, const Eigen::Vector4d& w,
                                const Eigen::Vector4d& f_min, const Eigen::Vector4d& f_max,
                                double cap);

// eq. (17) with the yaw torque request replaced by `yaw_torque` (the request's own: allocate()).
model::Vec6 allocate_with_yaw_torque(const Allocation& a, const model::Vec8& tau_request,
                                     double yaw_torque);

}  // namespace amsys::control
