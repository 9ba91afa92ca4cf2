#include "amsys/model/dynamics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

namespace amsys::model {
namespace {

// Forward-mode scalar carrying d/d(psi, theta, phi, theta1, theta2): M does not depend on
// x, y, z (cyclic coordinates), so five directions give every dM/dq_k exactly.
using Deriv5 = Eigen::Matrix<double, 5, 1>;
using AD = Eigen::AutoDiffScalar<Deriv5>;

// The two non-constant blocks of M: M(0:3, 3:8) = K and M(3:8, 3:8) = L; M(0:3, 0:3) = m_tot I3.
template <typename S>
struct MassBlocks {
  Eigen::Matrix<S, 3, 5> K;
  Eigen::Matrix<S, 5, 5> L;
};

// M = sum_i m_i Jv_i^T Jv_i + Jw_i^T I_i,w Jw_i (docs/model.md §4), written in the body frame:
// Jv_i = [I3 | R_b A_i] with A_i = [-S(r_i) Q_b | z_1 x (r_i - o_1) | z_2 x (r_i - o_2)] and
// Jw_i = R_b W_i with W_i = [Q_b | z_1 | z_2]; R_b drops out of every block except K.
template <typename S>
void mass_blocks(const VehicleParams& p, const S& psi, const S& theta, const S& phi,
                 const S& theta1, const S& theta2, bool payload, MassBlocks<S>& out) {
  using Mat35 = Eigen::Matrix<S, 3, 5>;
  const Mat3T<S> rb = body_rotation(psi, theta, phi);
  const Mat3T<S> qb = euler_rate_map_body(theta, phi);
  const ArmKinematicsT<S> arm = arm_kinematics(p, theta1, theta2);

  Mat35 sum_ma = Mat35::Zero();
  out.L.setZero();
  // Body 0: CoM at the body origin, so A_0 = 0 and only its rotation contributes.
  out.L.template topLeftCorner<3, 3>() = qb.transpose() * p.body_inertia.cast<S>() * qb;

  auto add_link = [&](double m, const Vec3T<S>& r, const Mat3T<S>* rot, const Mat3& inertia,
                      int joints) {
    Mat35 a;
    a.template leftCols<3>() = -skew<S>(r) * qb;
    a.col(3) = arm.joint1_axis.cross(r - arm.joint1_origin);
    if (joints >= 2) {
      a.col(4) = arm.joint2_axis.cross(r - arm.joint2_origin);
    } else {
      a.col(4).setZero();
    }
    sum_ma += m * a;
    out.L += m * (a.transpose() * a);
    if (rot != nullptr) {
      Mat35 w;
      w.template leftCols<3>() = qb;
      w.col(3) = arm.joint1_axis;
      if (joints >= 2) {
        w.col(4) = arm.joint2_axis;
      } else {
        w.col(4).setZero();
      }
      const Mat3T<S> ib = (*rot) * inertia.cast<S>() * rot->transpose();
      out.L += w.transpose() * (ib * w);
    }
  };
  add_link(p.link1_mass, arm.link1_com, &arm.link1_rotation, p.link1_inertia, 1);
  add_link(p.link2_mass, arm.link2_com, &arm.link2_rotation, p.link2_inertia, 2);
  if (payload && p.payload_mass > 0.0) {
    add_link(p.payload_mass, arm.end_effector, nullptr, Mat3::Zero(), 2);
  }
  out.K = rb * sum_ma;
}

void assemble(double m_tot, const Eigen::Matrix<double, 3, 5>& k,
              const Eigen::Matrix<double, 5, 5>& l, Mat8& m) {
  m.topLeftCorner<3, 3>() = Mat3::Identity() * m_tot;
  m.topRightCorner<3, 5>() = k;
  m.bottomLeftCorner<5, 3>() = k.transpose();
  // L is symmetric by construction; symmetrize against rounding so M = M^T exactly.
  m.bottomRightCorner<5, 5>() = 0.5 * (l + l.transpose());
}

// M and dM/dq_k for k = psi..theta2 (dM[j] = dM/dq_{3+j}).
struct MassAndDerivatives {
  Mat8 M;
  std::array<Mat8, 5> dM;
};

void mass_and_derivatives(const VehicleParams& p, const Vec8& q, bool payload,
                          MassAndDerivatives& out) {
  const AD psi(q[kPsi], 5, 0), theta(q[kTheta], 5, 1), phi(q[kPhi], 5, 2), theta1(q[kTheta1], 5, 3),
      theta2(q[kTheta2], 5, 4);
  MassBlocks<AD> blocks;
  mass_blocks<AD>(p, psi, theta, phi, theta1, theta2, payload, blocks);

  Eigen::Matrix<double, 3, 5> k;
  Eigen::Matrix<double, 5, 5> l;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) k(i, j) = blocks.K(i, j).value();
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) l(i, j) = blocks.L(i, j).value();
  }
  assemble(total_mass(p, payload), k, l, out.M);
  for (int d = 0; d < 5; ++d) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 5; ++j) k(i, j) = blocks.K(i, j).derivatives()[d];
    }
    for (int i = 0; i < 5; ++i) {
      for (int j = 0; j < 5; ++j) l(i, j) = blocks.L(i, j).derivatives()[d];
    }
    assemble(0.0, k, l, out.dM[static_cast<std::size_t>(d)]);
  }
}

// Christoffel form (docs/model.md §5.1): C_ij = 1/2 sum_k (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)
// qd_k = 1/2 (Mdot + D - D^T) with column j of D equal to (dM/dq_j) qd.
void coriolis_from_derivatives(const MassAndDerivatives& md, const Vec8& qd, Mat8& mdot, Mat8& c) {
  mdot.setZero();
  Mat8 dcols = Mat8::Zero();
  for (int d = 0; d < 5; ++d) {
    const Mat8& dm = md.dM[static_cast<std::size_t>(d)];
    mdot += dm * qd[3 + d];
    dcols.col(3 + d) = dm * qd;
  }
  c = 0.5 * (mdot + dcols - dcols.transpose());
}

// C q' = Mdot q' - 1/2 d(q'^T M q')/dq, cheaper than forming C.
Vec8 coriolis_vector_from_derivatives(const MassAndDerivatives& md, const Vec8& qd) {
  Vec8 mdot_qd = Vec8::Zero();
  Vec8 grad = Vec8::Zero();
  for (int d = 0; d < 5; ++d) {
    const Vec8 dm_qd = md.dM[static_cast<std::size_t>(d)] * qd;
    mdot_qd += dm_qd * qd[3 + d];
    grad[3 + d] = qd.dot(dm_qd);
  }
  return mdot_qd - 0.5 * grad;
}

// V = g m_tot z_cm, so G = dV/dq = g m_tot dz_cm/dq = g M(2, :)^T: the z row of M is
// sum_i m_i e3^T Jv_i (docs/model.md §6, G = g sum_i m_i Jv_i^T e3).
Vec8 gravity_from_mass(const VehicleParams& p, const Mat8& m) {
  return p.g * m.row(kZ).transpose();
}

// C q' by Newton-Euler (docs/model.md §5): C q' = sum_i Jv_i^T m_i a_i + Jw_i^T (I_i,w al_i +
// w_i x I_i,w w_i), where a_i = Jv_i_dot q' and al_i = Jw_i_dot q' are the CoM and angular
// accelerations at q'' = 0. They are the time derivatives of R_b A_i q'_r and R_b W_i q'_r along
// q', taken exactly with a one-direction dual number seeded with q'. Equal to the Christoffel C q'
// (the bias is unique), about ten times cheaper than differentiating M in five directions.
using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;

Vec3 value_of(const Vec3T<Dual>& v) {
  return Vec3(v.x().value(), v.y().value(), v.z().value());
}
Vec3 rate_of(const Vec3T<Dual>& v) {
  return Vec3(v.x().derivatives()[0], v.y().derivatives()[0], v.z().derivatives()[0]);
}

Vec8 coriolis_newton_euler(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload) {
  using D1 = Eigen::Matrix<double, 1, 1>;
  auto seeded = [&](int k) { return Dual(q[k], D1(qd[k])); };
  const Dual psi = seeded(kPsi), theta = seeded(kTheta), phi = seeded(kPhi),
             theta1 = seeded(kTheta1), theta2 = seeded(kTheta2);
  const Mat3T<Dual> rb = body_rotation(psi, theta, phi);
  const Mat3T<Dual> qb = euler_rate_map_body(theta, phi);
  const ArmKinematicsT<Dual> arm = arm_kinematics(p, theta1, theta2);
  const Vec3 euler_rates = qd.segment<3>(kPsi);
  const double t1d = qd[kTheta1], t2d = qd[kTheta2];

  Mat3 rbv;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rbv(i, j) = rb(i, j).value();
  }
  Mat3 qbv;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) qbv(i, j) = qb(i, j).value();
  }
  const Vec3T<Dual> omega_b = qb * euler_rates.cast<Dual>();  // body angular velocity, Sigma_b
  const Vec3 z1 = value_of(arm.joint1_axis), z2 = value_of(arm.joint2_axis);
  const Vec3 o1 = value_of(arm.joint1_origin), o2 = value_of(arm.joint2_origin);

  Vec8 out = Vec8::Zero();
  // Adds body i's share; `r` its CoM and `rot` its orientation in Sigma_b (rot = nullptr: point
  // mass).
  auto add_body = [&](double m, const Vec3T<Dual>& r, const Mat3T<Dual>* rot, const Mat3& inertia,
                      int joints) {
    // Velocity of the CoM relative to the body origin and angular velocity, both in Sigma_b.
    Vec3T<Dual> v_rel = omega_b.cross(r);
    Vec3T<Dual> w_rel = omega_b;
    if (joints >= 1) {
      v_rel += arm.joint1_axis.cross(r - arm.joint1_origin) * Dual(t1d);
      w_rel += arm.joint1_axis * Dual(t1d);
    }
    if (joints >= 2) {
      v_rel += arm.joint2_axis.cross(r - arm.joint2_origin) * Dual(t2d);
      w_rel += arm.joint2_axis * Dual(t2d);
    }
    const Vec3T<Dual> v_world =
        rb * v_rel;  // the body origin's own velocity is constant at q'' = 0
    const Vec3T<Dual> w_world = rb * w_rel;
    const Vec3 accel = rate_of(v_world);
    const Vec3 omega = value_of(w_world);
    const Vec3 alpha = rate_of(w_world);
    const Vec3 rv = value_of(r);
    // Force and moment the body needs for these accelerations, back in Sigma_b.
    const Vec3 force_b = rbv.transpose() * (m * accel);
    Vec3 moment_b = Vec3::Zero();
    if (rot != nullptr) {
      Mat3 rotv;
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) rotv(i, j) = (*rot)(i, j).value();
      }
      const Mat3 iw = rbv * rotv * inertia * rotv.transpose() * rbv.transpose();
      moment_b = rbv.transpose() * (iw * alpha + omega.cross(iw * omega));
    }
    // Jv_i^T f + Jw_i^T n with Jv_i = [I3 | R_b A_i], Jw_i = [0 | R_b W_i].
    out.head<3>() += rbv * force_b;
    out.segment<3>(kPsi) += qbv.transpose() * (rv.cross(force_b) + moment_b);
    if (joints >= 1) out[kTheta1] += z1.cross(rv - o1).dot(force_b) + z1.dot(moment_b);
    if (joints >= 2) out[kTheta2] += z2.cross(rv - o2).dot(force_b) + z2.dot(moment_b);
  };
  const Vec3T<Dual> origin = Vec3T<Dual>::Zero();
  const Mat3T<Dual> identity = Mat3T<Dual>::Identity();
  add_body(p.body_mass, origin, &identity, p.body_inertia, 0);
  add_body(p.link1_mass, arm.link1_com, &arm.link1_rotation, p.link1_inertia, 1);
  add_body(p.link2_mass, arm.link2_com, &arm.link2_rotation, p.link2_inertia, 2);
  if (payload && p.payload_mass > 0.0)
    add_body(p.payload_mass, arm.end_effector, nullptr, Mat3::Zero(), 2);
  return out;
}

Mat8 mass_matrix_double(const VehicleParams& p, const Vec8& q, bool payload) {
  MassBlocks<double> blocks;
  mass_blocks<double>(p, q[kPsi], q[kTheta], q[kPhi], q[kTheta1], q[kTheta2], payload, blocks);
  Mat8 m;
  assemble(total_mass(p, payload), blocks.K, blocks.L, m);
  return m;
}

}  // namespace

Mat86 input_matrix_n(const VehicleParams& p, const ActuatorGains& gains) {
  Mat86 n = Mat86::Zero();
  for (int j = 0; j < 4; ++j) {
    const std::size_t js = static_cast<std::size_t>(j);
    const double lambda = gains.thrust_efficiency[js];
    const Vec3 r = rotor_position(p, j);
    n(kZ, j) = lambda;
    n(kPsi, j) = lambda * rotor_yaw_sign(j) * p.gamma[js] * gains.drag_ratio_gain[js];
    n(kTheta, j) = lambda * (-r.x());  // moment about y_b of a thrust at body x
    n(kPhi, j) = lambda * r.y();       // moment about x_b of a thrust at body y
  }
  n(kTheta1, 4) = p.ktau[0] * gains.torque_efficiency[0];
  n(kTheta2, 5) = p.ktau[1] * gains.torque_efficiency[1];
  return n;
}

Mat86 input_matrix(const VehicleParams& p, const Vec8& q, const ActuatorGains& gains) {
  const Mat86 n = input_matrix_n(p, gains);
  // One cosine and sine per angle for both matrices.
  const double cth = std::cos(q[kTheta]), sth = std::sin(q[kTheta]);
  const double cph = std::cos(q[kPhi]), sph = std::sin(q[kPhi]);
  const Mat3 rb = body_rotation_cs(std::cos(q[kPsi]), std::sin(q[kPsi]), cth, sth, cph, sph);
  const Mat3 qbt = euler_rate_map_body_cs(cth, sth, cph, sph).transpose();  // Q_b^T = T_b^T R_b
  // Body moments in body-axis order (m_x, m_y, m_z) = (N row phi, N row theta, N row psi):
  // eq. (7) read literally would put the roll moment on the psi row (docs/model.md §7.2).
  Eigen::Matrix<double, 3, 6> moments;
  moments.row(0) = n.row(kPhi);
  moments.row(1) = n.row(kTheta);
  moments.row(2) = n.row(kPsi);
  Mat86 b = Mat86::Zero();
  b.topRows<3>() = rb.col(2) * n.row(kZ);  // R_b (0, 0, sum F)
  b.middleRows<3>(kPsi) = qbt * moments;
  b.bottomRows<2>() = n.bottomRows<2>();
  return b;
}

void evaluate_dynamics(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload,
                       const ActuatorGains& gains, DynamicsTerms& out) {
  MassAndDerivatives md;
  mass_and_derivatives(p, q, payload, md);
  out.M = md.M;
  coriolis_from_derivatives(md, qd, out.Mdot, out.C);
  out.Cqd = out.C * qd;
  out.G = gravity_from_mass(p, md.M);
  out.B = input_matrix(p, q, gains);
}

Mat8 mass_matrix(const VehicleParams& p, const Vec8& q, bool payload) {
  return mass_matrix_double(p, q, payload);
}

Vec8 gravity_vector(const VehicleParams& p, const Vec8& q, bool payload) {
  return gravity_from_mass(p, mass_matrix_double(p, q, payload));
}

Vec8 coriolis_vector(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload) {
  return coriolis_newton_euler(p, q, qd, payload);
}

Vec8 coriolis_vector_christoffel(const VehicleParams& p, const Vec8& q, const Vec8& qd,
                                 bool payload) {
  MassAndDerivatives md;
  mass_and_derivatives(p, q, payload, md);
  return coriolis_vector_from_derivatives(md, qd);
}

Vec8 forward_dynamics_tau(const VehicleParams& p, const Vec8& q, const Vec8& qd, const Vec8& tau,
                          bool payload) {
  return forward_dynamics_tau(dynamics_constants(p), q, qd, tau, payload);
}

Vec8 forward_dynamics(const VehicleParams& p, const Vec8& q, const Vec8& qd, const Vec6& u,
                      bool payload, const ActuatorGains& gains, const Vec8& d_ex) {
  const Vec8 tau = input_matrix(p, q, gains) * u - d_ex;
  return forward_dynamics_tau(p, q, qd, tau, payload);
}

double kinetic_energy(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload) {
  return 0.5 * qd.dot(mass_matrix_double(p, q, payload) * qd);
}

std::array<BodyState, 4> body_states(const VehicleParams& p, const Vec8& q, const Vec8& qd,
                                     bool payload) {
  const ArmKinematics arm = arm_kinematics(p, q);
  const Mat3 rb = body_rotation(q);
  std::array<BodyState, 4> bodies;
  auto fill = [&](BodyState& b, double m, const Vec3& r, const Mat3& rot, const Mat3& inertia,
                  int joints) {
    b.mass = m;
    b.position = q.head<3>() + rb * r;
    b.velocity = point_jacobian(p, q, r, joints) * qd;
    b.angular_velocity = angular_jacobian(p, q, joints) * qd;
    b.inertia_world = rb * rot * inertia * rot.transpose() * rb.transpose();
  };
  fill(bodies[0], p.body_mass, Vec3::Zero(), Mat3::Identity(), p.body_inertia, 0);
  fill(bodies[1], p.link1_mass, arm.link1_com, arm.link1_rotation, p.link1_inertia, 1);
  fill(bodies[2], p.link2_mass, arm.link2_com, arm.link2_rotation, p.link2_inertia, 2);
  fill(bodies[3], payload ? p.payload_mass : 0.0, arm.end_effector, arm.link2_rotation,
       Mat3::Zero(), 2);
  return bodies;
}

double potential_energy(const VehicleParams& p, const Vec8& q, bool payload) {
  const ArmKinematics arm = arm_kinematics(p, q);
  const Mat3 rb = body_rotation(q);
  auto height = [&](const Vec3& r) { return q[kZ] + rb.row(2).dot(r); };
  double mz = p.body_mass * q[kZ] + p.link1_mass * height(arm.link1_com) +
              p.link2_mass * height(arm.link2_com);
  if (payload) mz += p.payload_mass * height(arm.end_effector);
  return p.g * mz;
}

double energy(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload) {
  return kinetic_energy(p, q, qd, payload) + potential_energy(p, q, payload);
}

Vec3 linear_momentum(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload) {
  Vec3 sum = Vec3::Zero();
  for (const BodyState& b : body_states(p, q, qd, payload)) sum += b.mass * b.velocity;
  return sum;
}

Vec3 angular_momentum(const VehicleParams& p, const Vec8& q, const Vec8& qd, bool payload) {
  Vec3 sum = Vec3::Zero();
  for (const BodyState& b : body_states(p, q, qd, payload)) {
    sum += b.mass * b.position.cross(b.velocity) + b.inertia_world * b.angular_velocity;
  }
  return sum;
}

Vec6 hover_inputs(const VehicleParams& p, bool payload) {
  const Vec8 q = Vec8::Zero();
  const Vec8 g = gravity_vector(p, q, payload);
  const Mat86 b = input_matrix(p, q);
  // Rows z .. theta2 (B6, docs/model.md §7.2); x and y need no force with the body level.
  const Eigen::Matrix<double, 6, 6> b6 = b.bottomRows<6>();
  return b6.partialPivLu().solve(g.tail<6>());
}

}  // namespace amsys::model
