#pragma once

#include <array>

#include "amsys/model/actuators.hpp"
#include "amsys/model/kinematics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"

// Equations of motion M(q) q'' + C(q, q') q' + G(q) + d_ex = B(q) u (paper eq. 5) of the
// quadrotor (body 0), link 1, link 2 and, when held, the payload point mass (body 3).
// Derivation and every equation: docs/model.md. No heap allocation in any of these functions.
namespace amsys::model {

// B(q) = H N (eqs. 6-7) with the moment rows taken in body-axis order (docs/model.md §7.2):
// rows x, y, z = R_b e3 F_j; rows psi, theta, phi = T_b^T R_b m_b with m_b = (m_x, m_y, m_z);
// rows theta1, theta2 = Ktau. `gains` scale the real actuators (plant); controllers pass none.
Mat86 input_matrix(const VehicleParams& params, const Vec8& q, const ActuatorGains& gains = {});
// N of eq. (6), columns scaled by the gains (rows in the paper's order: psi row = yaw moment).
Mat86 input_matrix_n(const VehicleParams& params, const ActuatorGains& gains = {});

struct DynamicsTerms {
  Mat8 M;     // inertia matrix, symmetric positive definite
  Mat8 C;     // Coriolis/centrifugal matrix, Christoffel symbols of the first kind
  Vec8 Cqd;   // C q'
  Vec8 G;     // gravity vector dV/dq
  Mat86 B;    // input matrix
  Mat8 Mdot;  // dM/dt along q' (M_dot - 2C is skew-symmetric)
};

// All terms at (q, q'); exact derivatives of M by forward-mode automatic differentiation.
void evaluate_dynamics(const VehicleParams& params, const Vec8& q, const Vec8& qd, bool payload,
                       const ActuatorGains& gains, DynamicsTerms& out);

Mat8 mass_matrix(const VehicleParams& params, const Vec8& q, bool payload);
Vec8 gravity_vector(const VehicleParams& params, const Vec8& q, bool payload);
// C(q, q') q' without forming C, by Newton-Euler (what forward_dynamics uses).
Vec8 coriolis_vector(const VehicleParams& params, const Vec8& q, const Vec8& qd, bool payload);
// The same from the Christoffel symbols, M_dot q' - 1/2 d(q'^T M q')/dq (an independent check).
Vec8 coriolis_vector_christoffel(const VehicleParams& params, const Vec8& q, const Vec8& qd,
                                 bool payload);

// q'' = M^-1 (B u - C q' - G - d_ex).
Vec8 forward_dynamics(const VehicleParams& params, const Vec8& q, const Vec8& qd, const Vec6& u,
                      bool payload, const ActuatorGains& gains = {},
                      const Vec8& d_ex = Vec8::Zero());
// Same with a generalized force tau in place of B u.
Vec8 forward_dynamics_tau(const VehicleParams& params, const Vec8& q, const Vec8& qd,
                          const Vec8& tau, bool payload);

// What forward dynamics needs of a parameter set, with the sines and cosines of its constant
// angles (the DH twists) taken once: for evaluations in a loop (PlantCore remakes it when the
// payload's mass changes).
struct DynamicsConstants {
  struct Dh {
    double theta_offset = 0.0;
    double d = 0.0;
    double a = 0.0;
    double cos_alpha = 1.0;
    double sin_alpha = 0.0;
  };
  double g = 0.0;
  double body_mass = 0.0;
  double link1_mass = 0.0;
  double link2_mass = 0.0;
  double payload_mass = 0.0;
  Mat3 body_inertia = Mat3::Zero();
  Mat3 link1_inertia = Mat3::Zero();
  Mat3 link2_inertia = Mat3::Zero();
  Mat3 base_rotation = Mat3::Identity();
  double d0 = 0.0;
  std::array<Dh, 2> dh{};
  double link1_com_offset = 0.0;  // lc1 - a1
  double link2_com_offset = 0.0;  // lc2 - a2
};
DynamicsConstants dynamics_constants(const VehicleParams& params);

// The same q'' as forward_dynamics_tau from one pass over the kinematics (docs/model.md §8.1):
// M, C q' and G share their sines, cosines and body-frame terms, and M is solved through the
// Schur complement of its m_tot I3 block. Equal to M^-1 (tau - C q' - G) of the functions above
// up to rounding.
Vec8 forward_dynamics_tau(const DynamicsConstants& constants, const Vec8& q, const Vec8& qd,
                          const Vec8& tau, bool payload);
// The plant's form: tau = B(q) u + the external wrench's generalized force, given as
// n_u = N u (input_matrix_n with the actuator gains, times u: B(q) u = H(q) N u, §7.2), a world
// force and a body torque (wrench_generalized_force), all mapped with this evaluation's R_b, Q_b.
Vec8 forward_dynamics_nu(const DynamicsConstants& constants, const Vec8& q, const Vec8& qd,
                         const Vec8& n_u, const Vec3& force_world, const Vec3& torque_body,
                         bool payload);

double kinetic_energy(const VehicleParams& params, const Vec8& q, const Vec8& qd, bool payload);
// V = g sum_i m_i z_i (zero at z_i = 0), computed from the body positions.
double potential_energy(const VehicleParams& params, const Vec8& q, bool payload);
double energy(const VehicleParams& params, const Vec8& q, const Vec8& qd, bool payload);

// Motion of one rigid body of the model, in the world frame.
struct BodyState {
  double mass = 0.0;
  Vec3 position = Vec3::Zero();  // CoM
  Vec3 velocity = Vec3::Zero();  // CoM
  Vec3 angular_velocity = Vec3::Zero();
  Mat3 inertia_world = Mat3::Zero();  // about the CoM
};
// Bodies 0 (quadrotor), 1 (link 1), 2 (link 2), 3 (payload; mass 0 when not held).
std::array<BodyState, 4> body_states(const VehicleParams& params, const Vec8& q, const Vec8& qd,
                                     bool payload);
// Total linear momentum and angular momentum about the world origin.
Vec3 linear_momentum(const VehicleParams& params, const Vec8& q, const Vec8& qd, bool payload);
Vec3 angular_momentum(const VehicleParams& params, const Vec8& q, const Vec8& qd, bool payload);

// Equilibrium inputs with the body level and the arm hanging (theta = phi = theta1 = theta2 = 0):
// solves rows z..theta2 of B u = G. For the default set: F_j = m_tot g / 4, zero joint torques.
Vec6 hover_inputs(const VehicleParams& params, bool payload);

}  // namespace amsys::model
