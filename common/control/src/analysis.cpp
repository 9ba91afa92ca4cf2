#include "amsys/control/analysis.hpp"

#include <Eigen/Dense>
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

// Crossover scan of a return ratio L(jω) over 1e-3..1e5 rad/s (docs/control.md §9.2).
template <typename L>
LoopMargins margins_of(const L& at) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  LoopMargins m{kInf, kInf, kInf, kInf, kInf, kInf, kInf};
  const auto gain = [&](double w) { return std::abs(at(w)) - 1.0; };
  const auto imag = [&](double w) { return at(w).imag(); };
  constexpr int kPoints = 4000;
  const double w0 = 1e-3, w1 = 1e5;
  double prev_w = w0;
  for (int k = 1; k <= kPoints; ++k) {
    const double w = w0 * std::pow(w1 / w0, double(k) / kPoints);
    if ((gain(prev_w) > 0) != (gain(w) > 0)) {
      const double wc = bisect(gain, prev_w, w);
      double pm = std::arg(at(wc)) + std::numbers::pi;  // distance to -180°
      pm = std::remainder(pm, 2 * std::numbers::pi);
      const double dm = pm > 0 ? pm / wc : 0.0;
      if (pm * 180.0 / std::numbers::pi < m.min_phase_margin_deg) {
        m.min_phase_margin_deg = pm * 180.0 / std::numbers::pi;
        m.min_phase_crossover_rad_s = wc;
      }
      if (dm < m.delay_margin_s) {
        m.delay_margin_s = dm;
        m.phase_margin_deg = pm * 180.0 / std::numbers::pi;
        m.gain_crossover_rad_s = wc;
      }
    }
    if ((imag(prev_w) > 0) != (imag(w) > 0)) {
      const double wp = bisect(imag, prev_w, w);
      const std::complex<double> l = at(wp);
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

}  // namespace

LoopMargins loop_margins(const Eigen::MatrixXd& closed, int velocity, double inertia) {
  OpenLoop ol;
  ol.a = closed;
  ol.c = inertia * closed.row(velocity);  // τ_c = inertia * v̇ in the closed loop
  ol.a.row(velocity).setZero();
  ol.b = Eigen::VectorXd::Zero(closed.rows());
  ol.b(velocity) = 1.0 / inertia;
  return margins_of([&](double w) { return ol.at(w); });
}

namespace {

// One axis's controller at s = jω, linear in the measurement q_m, the force its estimator and
// DOb are fed (internal: its own command lagged and delayed as modelled; external: given) and
// the position reference r: τ = t_q q_m + t_f f + t_r r (t_f = 0 when internal).
struct AxisResponse {
  std::complex<double> t_q, t_f, t_r;
};

AxisResponse axis_response(const AxisLoopSpec& sp, std::complex<double> s, bool internal) {
  using C = std::complex<double>;
  const double th = sp.model_delay_s;
  const C x = s * th;
  // Predictor kernels: q gains ∫_0^θ τ a(t - τ) dτ, q̇ gains ∫_0^θ a(t - τ) dτ (series near 0).
  C kq, kv;
  if (std::abs(x) < 1e-3) {
    kq = th * th * (0.5 - x / 3.0 + x * x / 8.0);
    kv = th * (1.0 - x / 2.0 + x * x / 6.0);
  } else {
    kq = (1.0 - std::exp(-x) * (1.0 + x)) / (s * s);
    kv = (1.0 - std::exp(-x)) / s;
  }
  const C lag_m = 1.0 / (sp.model_lag_s * s + 1.0);
  const C delay_m = std::exp(-x);
  const Eigen::RowVectorXd& k = sp.k_mpc;
  const bool four = k.size() == 4;
  const double k_u = k(0), k_a = four ? k(1) : 0.0, k_v = k(four ? 2 : 1), k_q = k(four ? 3 : 2);
  const double mn = sp.nominal_inertia, g = sp.dob_bandwidth;
  const C q_filter = g / (s + g);
  // The force the DOb (and the estimator) is fed, per unit of the command τ (internal).
  const C fed = delay_m * lag_m;
  // Estimate per unit of the measurement q_m (…_y) and of the fed force (…_f).
  C q_y = 1.0, q_f = 0.0, v_y = s, v_f = 0.0;
  if (sp.kalman != nullptr) {
    // x_k = A_f x_{k-1} + (I - K H) Γ f_k + K y_k, A_f = (I - K H) Φ: X = (I - A_f/z)^-1 (…).
    const estimation::KalmanAxis& kf = *sp.kalman;
    Eigen::Matrix3d ikh = Eigen::Matrix3d::Identity();
    ikh.col(0) -= kf.gain;
    const Eigen::Matrix3d af = ikh * kf.phi;
    const C z_inv = std::exp(-s * sp.period_s);
    const Eigen::Matrix3cd m = Eigen::Matrix3cd::Identity() - z_inv * af.cast<C>();
    const auto lu = m.partialPivLu();
    const Eigen::Vector3cd hy = lu.solve(kf.gain.cast<C>());
    const Eigen::Vector3cd hf = lu.solve((ikh * kf.gamma).cast<C>());
    q_y = hy(0);
    v_y = hy(1);
    q_f = hf(0);
    v_f = hf(1);
  }
  // Unknowns τ, u:
  //   MPC: d_u u + (k_v + k_q θ) q̇̂ + k_q q̂ = k_q r,  d_u = s + k_u + lag_m (k_a + k_v kv + k_q kq)
  //   DOb: τ - Mn u - Q f - (Q - 1) Mn g q̇̂ = 0,  with q̂, q̇̂ = (…_y) q_m + (…_f) f.
  const C d_u = s + k_u + lag_m * (k_a + k_v * kv + k_q * kq);
  const C kv_eff = k_v + k_q * th;
  const C est_f = kv_eff * v_f + k_q * q_f;  // MPC row per unit of f
  Eigen::Matrix2cd a;
  Eigen::Matrix<C, 2, 3> rhs;  // columns: q_m, f, r
  a(0, 1) = d_u;
  a(1, 1) = -mn;
  rhs(0, 0) = -(kv_eff * v_y + k_q * q_y);
  rhs(1, 0) = (q_filter - 1.0) * mn * g * v_y;
  rhs(0, 2) = k_q;
  rhs(1, 2) = 0.0;
  if (internal) {
    a(0, 0) = est_f * fed;
    a(1, 0) = 1.0 - q_filter * fed - (q_filter - 1.0) * mn * g * v_f * fed;
    rhs(0, 1) = 0.0;
    rhs(1, 1) = 0.0;
  } else {
    a(0, 0) = 0.0;
    a(1, 0) = 1.0;
    rhs(0, 1) = -est_f;
    rhs(1, 1) = q_filter + (q_filter - 1.0) * mn * g * v_f;
  }
  const Eigen::Matrix<C, 2, 3> sol = a.partialPivLu().solve(rhs);
  return {sol(0, 0), sol(0, 1), sol(0, 2)};
}

}  // namespace

std::complex<double> axis_return_ratio(const AxisLoopSpec& sp, double w_rad_s) {
  using C = std::complex<double>;
  const C s(0.0, w_rad_s);
  const AxisResponse r = axis_response(sp, s, true);
  const C lag_p = 1.0 / (sp.plant_lag_s * s + 1.0);
  const C delay_p = std::exp(-s * sp.plant_delay_s);
  // q_m = e^{-s T_p} w / (M s²); returned force = lag_p τ.
  return -lag_p * delay_p * r.t_q / (sp.inertia * s * s);
}

std::complex<double> cascade_return_ratio(const AxisLoopSpec& position,
                                          const AxisLoopSpec& attitude, double weight,
                                          double w_rad_s) {
  using C = std::complex<double>;
  const C s(0.0, w_rad_s);
  const AxisResponse px = axis_response(position, s, false);
  const AxisResponse pa = axis_response(attitude, s, true);
  const C delay_p = std::exp(-s * attitude.plant_delay_s);
  const C lag_p = 1.0 / (attitude.plant_lag_s * s + 1.0);
  // Per unit of the torque w reaching the plant: σ = w/(J s²), p̈ = g σ (weight/mass = g).
  const C sigma = 1.0 / (attitude.inertia * s * s);
  const C sigma_m = delay_p * sigma;
  const C p_m = delay_p * (weight / position.inertia) * sigma / (s * s);
  // Position loop fed with the horizontal force the measured attitude makes; eq. (16).
  const C tau_p = px.t_q * p_m + px.t_f * (weight * sigma_m);
  const C sigma_r = tau_p / weight;
  const C tau_s = pa.t_q * sigma_m + pa.t_r * sigma_r;
  return -lag_p * tau_s;
}

LoopMargins cascade_margins(const AxisLoopSpec& position, const AxisLoopSpec& attitude,
                            double weight) {
  return margins_of([&](double w) { return cascade_return_ratio(position, attitude, weight, w); });
}

std::complex<double> cascade_outer_return_ratio(const AxisLoopSpec& position,
                                                const AxisLoopSpec& attitude, double weight,
                                                double w_rad_s) {
  using C = std::complex<double>;
  const C s(0.0, w_rad_s);
  const AxisResponse px = axis_response(position, s, false);
  const AxisResponse pa = axis_response(attitude, s, true);
  const C delay_p = std::exp(-s * attitude.plant_delay_s);
  const C lag_p = 1.0 / (attitude.plant_lag_s * s + 1.0);
  // Per unit of the attitude reference σ_r: the closed attitude loop, J s² σ = lag_p τ_σ,
  // τ_σ = t_q σ_m + t_r σ_r, σ_m = e^{-sT} σ.
  const C sigma = lag_p * pa.t_r / (attitude.inertia * s * s - lag_p * delay_p * pa.t_q);
  const C sigma_m = delay_p * sigma;
  const C p_m = delay_p * (weight / position.inertia) * sigma / (s * s);
  const C tau_p = px.t_q * p_m + px.t_f * (weight * sigma_m);
  return -tau_p / weight;
}

LoopMargins cascade_outer_margins(const AxisLoopSpec& position, const AxisLoopSpec& attitude,
                                  double weight) {
  return margins_of(
      [&](double w) { return cascade_outer_return_ratio(position, attitude, weight, w); });
}

LoopMargins axis_margins(const AxisLoopSpec& spec) {
  if (spec.k_mpc.size() != 3 && spec.k_mpc.size() != 4) {
    throw std::invalid_argument("axis_margins: K must have 3 or 4 entries");
  }
  return margins_of([&](double w) { return axis_return_ratio(spec, w); });
}

}  // namespace amsys::control
