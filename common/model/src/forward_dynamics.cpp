// Forward dynamics for integration in a loop (docs/model.md §8.1): the same equations as
// mass_matrix, coriolis_vector, gravity_vector and input_matrix (§§4-7), evaluated in one pass
// that shares the sines, cosines and kinematics between them, in the body frame, with plain
// fixed-size double arithmetic, and solved through the Schur complement of M's m_tot I3 block.
#include <cmath>

#include "amsys/model/dynamics.hpp"

namespace amsys::model {

DynamicsConstants dynamics_constants(const VehicleParams& p) {
  DynamicsConstants c;
  c.g = p.g;
  c.body_mass = p.body_mass;
  c.link1_mass = p.link1_mass;
  c.link2_mass = p.link2_mass;
  c.payload_mass = p.payload_mass;
  c.body_inertia = p.body_inertia;
  c.link1_inertia = p.link1_inertia;
  c.link2_inertia = p.link2_inertia;
  c.base_rotation = p.base_rotation;
  c.d0 = p.d0;
  for (std::size_t i = 0; i < 2; ++i) {
    c.dh[i].theta_offset = p.dh[i].theta_offset;
    c.dh[i].d = p.dh[i].d;
    c.dh[i].a = p.dh[i].a;
    c.dh[i].cos_alpha = std::cos(p.dh[i].alpha);
    c.dh[i].sin_alpha = std::sin(p.dh[i].alpha);
  }
  c.link1_com_offset = p.lc1 - p.dh[0].a;
  c.link2_com_offset = p.lc2 - p.dh[1].a;
  return c;
}

namespace {

using Mat35 = Eigen::Matrix<double, 3, 5>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;

// 3x3 products written out: Eigen's small fixed-size products are not always inlined at -O2,
// and these run some thirty times per evaluation.
inline Vec3 mul(const Mat3& a, const Vec3& x) {
  return Vec3(a(0, 0) * x[0] + a(0, 1) * x[1] + a(0, 2) * x[2],
              a(1, 0) * x[0] + a(1, 1) * x[1] + a(1, 2) * x[2],
              a(2, 0) * x[0] + a(2, 1) * x[1] + a(2, 2) * x[2]);
}
// a^T x
inline Vec3 mul_t(const Mat3& a, const Vec3& x) {
  return Vec3(a(0, 0) * x[0] + a(1, 0) * x[1] + a(2, 0) * x[2],
              a(0, 1) * x[0] + a(1, 1) * x[1] + a(2, 1) * x[2],
              a(0, 2) * x[0] + a(1, 2) * x[1] + a(2, 2) * x[2]);
}
inline Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r;
  r.col(0) = mul(a, Vec3(b.col(0)));
  r.col(1) = mul(a, Vec3(b.col(1)));
  r.col(2) = mul(a, Vec3(b.col(2)));
  return r;
}
// a^T b
inline Mat3 mul_t(const Mat3& a, const Mat3& b) {
  Mat3 r;
  r.col(0) = mul_t(a, Vec3(b.col(0)));
  r.col(1) = mul_t(a, Vec3(b.col(1)));
  r.col(2) = mul_t(a, Vec3(b.col(2)));
  return r;
}
// a b a^T
inline Mat3 congruence(const Mat3& a, const Mat3& b) {
  return mul(mul(a, b), Mat3(a.transpose()));
}

// rot and trans of A = Rz(theta) Tz(d) Tx(a) Rx(alpha) (docs/model.md §3.2).
void dh(const DynamicsConstants::Dh& row, double joint, Mat3& rot, Vec3& trans) {
  const double th = joint + row.theta_offset;
  const double c = std::cos(th), s = std::sin(th);
  const double ca = row.cos_alpha, sa = row.sin_alpha;
  rot << c, -s * ca, s * sa,  //
      s, c * ca, -c * sa,     //
      0.0, sa, ca;
  trans << c * row.a, s * row.a, row.d;
}

// The q-dependent terms of one evaluation: R_b, Q_b, M's blocks K and L, and the bias
// C q' + G, all from one set of sines and cosines.
struct Terms {
  Mat3 rb;
  Mat3 qb;
  Mat35 k;  // M(0:3, 3:8)
  Mat5 l;   // M(3:8, 3:8)
  Vec8 bias;
  double m_tot = 0.0;
};

// One body's share of M and of the Newton-Euler bias, in Sigma_b (docs/model.md §8.1).
struct Accumulators {
  Vec3 first_moment = Vec3::Zero();  // sum m_i r_i
  Vec3 k_j1 = Vec3::Zero();          // sum m_i z_1 x (r_i - o_1)
  Vec3 k_j2 = Vec3::Zero();          // sum m_i z_2 x (r_i - o_2)
  Mat3 p = Mat3::Zero();             // L' block (omega_b, omega_b)
  Vec3 p1 = Vec3::Zero();            // L' block (omega_b, theta1)
  Vec3 p2 = Vec3::Zero();            // L' block (omega_b, theta2)
  double l11 = 0.0, l12 = 0.0, l22 = 0.0;
  Vec3 force = Vec3::Zero();   // sum f_i
  Vec3 moment = Vec3::Zero();  // sum r_i x f_i + n_i
  double tau1 = 0.0, tau2 = 0.0;
};

void evaluate(const DynamicsConstants& c, const Vec8& q, const Vec8& qd, bool payload, Terms& t) {
  const double cps = std::cos(q[kPsi]), sps = std::sin(q[kPsi]);
  const double cth = std::cos(q[kTheta]), sth = std::sin(q[kTheta]);
  const double cph = std::cos(q[kPhi]), sph = std::sin(q[kPhi]);
  t.rb = body_rotation_cs(cps, sps, cth, sth, cph, sph);
  t.qb = euler_rate_map_body_cs(cth, sth, cph, sph);

  // Arm in Sigma_b (§3.2).
  Mat3 a1r, a2r;
  Vec3 a1t, a2t;
  dh(c.dh[0], q[kTheta1], a1r, a1t);
  dh(c.dh[1], q[kTheta2], a2r, a2t);
  const Vec3 o1(0.0, 0.0, -c.d0);
  const Vec3 z1 = c.base_rotation.col(2);
  const Mat3 r1 = mul(c.base_rotation, a1r);
  const Vec3 o2 = o1 + mul(c.base_rotation, a1t);
  const Vec3 z2 = r1.col(2);
  const Mat3 r2 = mul(r1, a2r);
  const Vec3 pe = o2 + mul(r1, a2t);
  const Vec3 com1 = o2 + r1.col(0) * c.link1_com_offset;
  const Vec3 com2 = pe + r2.col(0) * c.link2_com_offset;

  // Rates along q' at q'' = 0. Everything past joint j turns about z_j through o_j at
  // theta_j', so a point's rate is the joint Jacobian column times the joint rate.
  const double w1 = qd[kTheta1], w2 = qd[kTheta2];
  const Vec3 eta_d = qd.segment<3>(kPsi);
  const Vec3 omega_b = mul(t.qb, eta_d);  // body angular velocity in Sigma_b
  // d/dt Q_b = theta' dQ_b/dtheta + phi' dQ_b/dphi, applied to the (held) Euler rates.
  const double thd = qd[kTheta], phd = qd[kPhi];
  const Vec3 qb0_rate(-cth * thd, -sth * sph * thd + cth * cph * phd,
                      -sth * cph * thd - cth * sph * phd);
  const Vec3 qb1_rate(0.0, -sph * phd, -cph * phd);
  const Vec3 omega_b_rate = qb0_rate * eta_d[0] + qb1_rate * eta_d[1];
  const Vec3 z2_rate = w1 * z1.cross(z2);
  const Vec3 o2_rate = w1 * z1.cross(o2 - o1);
  const Vec3 omega_j1 = w1 * z1;  // link 1's angular velocity relative to Sigma_b
  const Vec3 omega_j2 = omega_j1 + w2 * z2;

  Accumulators s;
  // A link or point mass at r; `joints` joints lie between Sigma_b and it; `ib` its inertia
  // about its CoM in Sigma_b axes (nullptr: point mass).
  auto add = [&](double m, const Vec3& r, const Mat3* ib, int joints) {
    const Vec3 j1 = z1.cross(r - o1);
    const Vec3 j2 = joints >= 2 ? Vec3(z2.cross(r - o2)) : Vec3::Zero();
    const Vec3 rd = w1 * j1 + w2 * j2;  // r'
    Vec3 rdd = w1 * z1.cross(rd);       // r'' at q'' = 0
    if (joints >= 2) rdd += w2 * (z2_rate.cross(r - o2) + z2.cross(rd - o2_rate));
    // M: the terms of m A_i^T A_i in omega_b coordinates (A_i' = [-S(r) | j1 | j2]).
    s.first_moment += m * r;
    s.k_j1 += m * j1;
    s.k_j2 += m * j2;
    s.p += m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
    s.p1 += m * r.cross(j1);
    s.p2 += m * r.cross(j2);
    s.l11 += m * j1.squaredNorm();
    s.l12 += m * j1.dot(j2);
    s.l22 += m * j2.squaredNorm();
    // Bias: CoM acceleration and force in Sigma_b.
    const Vec3 v = omega_b.cross(r) + rd;
    const Vec3 v_rate = omega_b_rate.cross(r) + omega_b.cross(rd) + rdd;
    const Vec3 f = m * (omega_b.cross(v) + v_rate);
    Vec3 n = Vec3::Zero();
    if (ib != nullptr) {
      // W_i' = [I3 | z1 | z2]: the rotational share of L'.
      const Vec3 ib_z1 = mul(*ib, z1);
      s.p += *ib;
      s.p1 += ib_z1;
      s.l11 += z1.dot(ib_z1);
      const Vec3 omega_j = joints >= 2 ? omega_j2 : omega_j1;
      const Vec3 omega_j_rate = joints >= 2 ? Vec3(w2 * z2_rate) : Vec3::Zero();
      if (joints >= 2) {
        const Vec3 ib_z2 = mul(*ib, z2);
        s.p2 += ib_z2;
        s.l12 += z1.dot(ib_z2);
        s.l22 += z2.dot(ib_z2);
      }
      const Vec3 w = omega_b + omega_j;
      const Vec3 alpha = omega_b.cross(omega_j) + omega_b_rate + omega_j_rate;
      n = mul(*ib, alpha) + w.cross(mul(*ib, w));
    }
    s.force += f;
    s.moment += r.cross(f) + n;
    s.tau1 += j1.dot(f) + z1.dot(n);
    if (joints >= 2) s.tau2 += j2.dot(f) + z2.dot(n);
  };
  const Mat3 ib1 = congruence(r1, c.link1_inertia);
  const Mat3 ib2 = congruence(r2, c.link2_inertia);
  add(c.link1_mass, com1, &ib1, 1);
  add(c.link2_mass, com2, &ib2, 2);
  const bool with_payload = payload && c.payload_mass > 0.0;
  if (with_payload) add(c.payload_mass, pe, nullptr, 2);
  // Body 0: CoM at the origin, so only its rotation counts.
  s.p += c.body_inertia;
  s.moment += mul(c.body_inertia, omega_b_rate) + omega_b.cross(mul(c.body_inertia, omega_b));

  // M (§4): K = R_b [-S(sum m r) Q_b | k_j1 | k_j2], L = Qt^T L' Qt with Qt = blkdiag(Q_b, I2).
  const Vec3& fm = s.first_moment;
  t.k.leftCols<3>() = mul(t.rb, mul(skew<double>(Vec3(-fm)), t.qb));
  t.k.col(3) = mul(t.rb, s.k_j1);
  t.k.col(4) = mul(t.rb, s.k_j2);
  t.l.topLeftCorner<3, 3>() = mul_t(t.qb, mul(s.p, t.qb));
  t.l.block<3, 1>(0, 3) = mul_t(t.qb, s.p1);
  t.l.block<3, 1>(0, 4) = mul_t(t.qb, s.p2);
  t.l(3, 3) = s.l11;
  t.l(3, 4) = s.l12;
  t.l(4, 4) = s.l22;
  // L' is symmetric by construction; take the upper triangle so that L = L^T exactly.
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < i; ++j) t.l(i, j) = t.l(j, i);
  }
  t.m_tot = c.body_mass + c.link1_mass + c.link2_mass + (payload ? c.payload_mass : 0.0);

  // C q' (§5.2) plus G = g M(z, :)^T (§6).
  t.bias.head<3>() = mul(t.rb, s.force);
  t.bias.segment<3>(kPsi) = mul_t(t.qb, s.moment);
  t.bias[kTheta1] = s.tau1;
  t.bias[kTheta2] = s.tau2;
  t.bias[kZ] += c.g * t.m_tot;
  t.bias.tail<5>() += c.g * t.k.row(kZ).transpose();
}

// M x = rhs with M = [m I3, K; K^T, L]: the Schur complement S = L - K^T K / m is SPD (as M
// is); symmetric elimination on its upper triangle (L D L^T, the forward substitution fused).
Vec8 solve(const Terms& t, const Vec8& rhs) {
  const double inv_m = 1.0 / t.m_tot;
  Mat5 s;
#pragma GCC unroll 5
  for (int j = 0; j < 5; ++j) {
#pragma GCC unroll 5
    for (int i = 0; i <= j; ++i) s(i, j) = t.l(i, j) - t.k.col(i).dot(t.k.col(j)) * inv_m;
  }
  const Vec3 f = rhs.head<3>();
  Vec5 y = rhs.tail<5>() - t.k.transpose() * (f * inv_m);
  Vec5 inv_d;
#pragma GCC unroll 5
  for (int k = 0; k < 5; ++k) {
    inv_d[k] = 1.0 / s(k, k);
#pragma GCC unroll 5
    for (int i = k + 1; i < 5; ++i) {
      const double l_ik = s(k, i) * inv_d[k];
#pragma GCC unroll 5
      for (int j = i; j < 5; ++j) s(i, j) -= l_ik * s(k, j);
      y[i] -= l_ik * y[k];
    }
  }
#pragma GCC unroll 5
  for (int i = 4; i >= 0; --i) {
    double v = y[i];
#pragma GCC unroll 5
    for (int j = i + 1; j < 5; ++j) v -= s(i, j) * y[j];
    y[i] = v * inv_d[i];
  }
  Vec8 x;
  x.head<3>() = (f - t.k * y) * inv_m;
  x.tail<5>() = y;
  return x;
}

}  // namespace

Vec8 forward_dynamics_tau(const DynamicsConstants& c, const Vec8& q, const Vec8& qd,
                          const Vec8& tau, bool payload) {
  Terms t;
  evaluate(c, q, qd, payload, t);
  return solve(t, tau - t.bias);
}

Vec8 forward_dynamics_nu(const DynamicsConstants& c, const Vec8& q, const Vec8& qd, const Vec8& n_u,
                         const Vec3& force_world, const Vec3& torque_body, bool payload) {
  Terms t;
  evaluate(c, q, qd, payload, t);
  // B(q) u = H(q) N u (§7.2) plus the wrench (§16.3), with R_b and Q_b of this evaluation.
  Vec8 tau;
  tau.head<3>() = t.rb.col(2) * n_u[kZ] + force_world;
  const Vec3 moment_b = Vec3(n_u[kPhi], n_u[kTheta], n_u[kPsi]) + torque_body;
  tau.segment<3>(kPsi) = mul_t(t.qb, moment_b);
  tau.tail<2>() = n_u.tail<2>();
  return solve(t, tau - t.bias);
}

}  // namespace amsys::model
