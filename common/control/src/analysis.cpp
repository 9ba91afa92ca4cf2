#include "amsys/control/analysis.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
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

namespace amsys::control {

namespace {

// L(jω) of the loop broken at the actuator: x' = A x + B w, τ = C x; negative feedback sign.
struct OpenLoop {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
  std::complex<double> at(double w) const {
    const Eigen::Index n = a.rows();
    const Eigen::MatrixXcd m = std::complex<double>(0.0, w) * Eigen::MatrixXcd::Identity(n, n) -
                               a.cast<std::complex<double>>();
    const Eigen::VectorXcd x = m.partialPivLu().solve(b.cast<std::complex<double>>());
    return -(c.cast<std::complex<double>>() * x)(0);
  }
};

// Phase of L in (-360°, 0°], unwrapped along increasing ω is not needed: a crossover of -180°
// is where Im L changes sign with Re L < 0.
template <typename F>
double bisect(F f, double lo, double hi) {
  for (int k = 0; k < 60; ++k) {
    const double mid = std::sqrt(lo * hi);
    ((f(lo) > 0) == (f(mid) > 0) ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

}  // namespace

LoopMargins loop_margins(const Eigen::MatrixXd& closed, int velocity, double inertia) {
  OpenLoop ol;
  ol.a = closed;
  ol.c = inertia * closed.row(velocity);  // τ_c = inertia * v̇ in the closed loop
  ol.a.row(velocity).setZero();
  ol.b = Eigen::VectorXd::Zero(closed.rows());
  ol.b(velocity) = 1.0 / inertia;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  LoopMargins m{kInf, kInf, kInf, kInf, kInf};
  const auto gain = [&](double w) { return std::abs(ol.at(w)) - 1.0; };
  const auto imag = [&](double w) { return ol.at(w).imag(); };
  constexpr int kPoints = 4000;
  const double w0 = 1e-3, w1 = 1e5;
  double prev_w = w0;
  for (int k = 1; k <= kPoints; ++k) {
    const double w = w0 * std::pow(w1 / w0, double(k) / kPoints);
    if ((gain(prev_w) > 0) != (gain(w) > 0)) {
      const double wc = bisect(gain, prev_w, w);
      double pm = std::arg(ol.at(wc)) + std::numbers::pi;  // distance to -180°
      pm = std::remainder(pm, 2 * std::numbers::pi);
      const double dm = pm > 0 ? pm / wc : 0.0;
      if (dm < m.delay_margin_s) {
        m.delay_margin_s = dm;
        m.phase_margin_deg = pm * 180.0 / std::numbers::pi;
        m.gain_crossover_rad_s = wc;
      }
    }
    if ((imag(prev_w) > 0) != (imag(w) > 0)) {
      const double wp = bisect(imag, prev_w, w);
      const std::complex<double> l = ol.at(wp);
      if (l.real() < 0) {
        const double gm = -20.0 * std::log10(std::abs(l));
        if (std::abs(gm) < std::abs(m.gain_margin_db)) {
          m.gain_margin_db = gm;
          m.phase_crossover_rad_s = wp;
        }
      }
    }
    prev_w = w;
  }
  return m;
}

}  // namespace amsys::control
