#include "amsys/control/analysis.hpp"

#include <algorithm>
#include <complex>
#include <stdexcept>

#include "amsys/linalg/linalg.hpp"
#include "amsys/model/params.hpp"

namespace amsys::control {

Eigen::Matrix4d axis_loop_matrix(double m, double mn, double g, const Eigen::RowVector3d& k) {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  // q̇ = v
  a(0, 1) = 1.0;
  // v̇ = (Mn u + z - Mn g v) / M
  a(1, 1) = -mn * g / m;
  a(1, 2) = 1.0 / m;
  a(1, 3) = mn / m;
  // ż = -g z + g (τ + Mn g v) with τ = Mn u + z - Mn g v  =>  ż = g Mn u
  a(2, 3) = g * mn;
  // u̇ = -K [u; v; q]
  a(3, 0) = -k(2);
  a(3, 1) = -k(1);
  a(3, 3) = -k(0);
  return a;
}

Eigen::Matrix<double, 8, 8> cascade_matrix(const ControllerDesign& design, int position_axis) {
  if (position_axis != model::kX && position_axis != model::kY) {
    throw std::invalid_argument("cascade_matrix: position axis must be x or y");
  }
  const int sigma_axis = position_axis == model::kX ? model::kTheta : model::kPhi;
  const model::VehicleParams& v = design.nominal_vehicle();
  const double mass = model::total_mass(v, false);
  const double weight = mass * v.g;
  const ControllerProfile& p = design.profile();
  const AxisTuning& tp = p.axes[static_cast<std::size_t>(position_axis)];
  const AxisTuning& ts = p.axes[static_cast<std::size_t>(sigma_axis)];
  const Eigen::RowVector3d kp = design.axis(position_axis).k_mpc;
  const Eigen::RowVector3d ks = design.axis(sigma_axis).k_mpc;
  const double j = design.rigid_body_inertia()(sigma_axis);
  const double mnp = tp.nominal_inertia, gp = tp.dob_bandwidth;
  const double mns = ts.nominal_inertia, gs = ts.dob_bandwidth;
  // The y-φ pair has the sign flipped twice (force -m g φ, φ_r = -f_y / f_z): same matrix.
  Eigen::Matrix<double, 8, 8> a = Eigen::Matrix<double, 8, 8>::Zero();
  enum { P = 0, V, ZP, UP, S, W, ZS, US };
  a(P, V) = 1.0;
  a(V, S) = weight / mass;  // p̈ = g σ
  // Position DOb fed with the produced horizontal force m g σ.
  a(ZP, ZP) = -gp;
  a(ZP, S) = gp * weight;
  a(ZP, V) = gp * mnp * gp;
  a(UP, UP) = -kp(0);
  a(UP, V) = -kp(1);
  a(UP, P) = -kp(2);
  // σ_r = f / (m g), f = Mn_p u_p + z_p - Mn_p g_p ṗ
  a(S, W) = 1.0;
  a(W, W) = -mns * gs / j;
  a(W, ZS) = 1.0 / j;
  a(W, US) = mns / j;
  a(ZS, US) = gs * mns;
  a(US, US) = -ks(0);
  a(US, W) = -ks(1);
  a(US, S) = -ks(2);
  const double c = ks(2) / weight;  // u̇_σ = ... + K3 σ_r
  a(US, UP) += c * mnp;
  a(US, ZP) += c;
  a(US, V) += -c * mnp * gp;
  return a;
}

Eigen::VectorXcd sorted_eigenvalues(const Eigen::MatrixXd& m) {
  Eigen::VectorXcd ev = linalg::eigenvalues(m);
  std::sort(ev.data(), ev.data() + ev.size(),
            [](const std::complex<double>& x, const std::complex<double>& y) {
              if (x.real() != y.real()) return x.real() > y.real();  // least stable first
              return x.imag() < y.imag();
            });
  return ev;
}

}  // namespace amsys::control
