#include "amsys/control/controller.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "amsys/model/dynamics.hpp"

namespace amsys::control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// ζ = [x y z ψ θ1 θ2] in q order.
constexpr std::array<int, 6> kZetaAxes = {model::kX,   model::kY,      model::kZ,
                                          model::kPsi, model::kTheta1, model::kTheta2};
// Rows of w = [f_z, τ_ψ, τ_θ, τ_φ] (the rotor block of B6) in q order.
constexpr std::array<int, 4> kRotorAxes = {model::kZ, model::kPsi, model::kTheta, model::kPhi};

// The heading reference taken the short way round (docs/control.md §9.5): a heading given up for
// turns returns to the equivalent of its reference nearest to it, not by unwinding the turns.
// Within half a turn of the heading the reference is used as it is, bit for bit.
double nearest_heading_reference(double psi_ref, double psi) {
  constexpr double kTurn = 2.0 * std::numbers::pi;
  const double e = psi - psi_ref;
  if (std::abs(e) <= std::numbers::pi) return psi_ref;
  return psi_ref + kTurn * std::round(e / kTurn);
}

}  // namespace

AxisMpc::AxisMpc(const LaguerreParams& params, double period_s,
                 const ConstraintSettings& constraints, double lag)
    : design(design_laguerre_mpc(params)), lag_s(lag) {
  const int n = params.terms;
  k_mpc = design.k_mpc;
  l0 = design.l0;
  Eigen::MatrixXd omega_inv_d = design.omega.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
  omega_inv = omega_inv_d;
  Eigen::MatrixXd eta_gain_d = -omega_inv_d * design.psi;
  eta_gain = eta_gain_d;
  if (lag_s > 0.0) {
    // docs/control.md §10.1: the lag enters the design model as a fourth state.
    states = 4;
    lagged = design_lagged_mpc(params, lag_s);
    k_mpc4 = lagged.k_mpc;
    omega_inv_d = lagged.omega.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
    omega_inv = omega_inv_d;
    eta_gain_d = -omega_inv_d * lagged.psi;
    eta_gain4 = eta_gain_d;
  }
  instants = constraints.instant_count;
  Eigen::MatrixXd r(instants, n);
  for (int j = 0; j < instants; ++j) {
    // u_k = u_{k-1} + Ts L(0)^T η is what is applied; later instants add the predicted change of
    // the actual (unweighted) input, docs/control.md §2.4.
    r.row(j) = period_s * design.l0.transpose();
    const double tau = constraints.instants_s[static_cast<std::size_t>(j)];
    if (tau > 0.0) r.row(j) += predicted_input_change_row(design, tau);
  }
  Eigen::MatrixXd m(2 * instants, n);
  m << r, -r;
  rows = m;
  const Eigen::MatrixXd h_d = m * omega_inv_d * m.transpose();
  h = h_d;
  const Eigen::MatrixXd rg = m * eta_gain_d;
  if (states == 4) {
    rows_gain4 = rg;
  } else {
    rows_gain = rg;
  }
}

estimation::EstimatorConfig estimator_config(const ControllerProfile& profile,
                                             const model::VehicleParams& nominal) {
  estimation::EstimatorConfig c;
  c.kind = profile.estimator.kind;
  c.period_s = profile.period_s;
  c.measurement_bias = profile.estimator.measurement_bias;
  c.lpf_cutoff = profile.estimator.lpf_cutoff;
  // docs/control.md §2.1: the filter's input model uses the nominal rigid-body inertias diag M(q0),
  // not Mn (with Mn ≫ the true inertia it fails even without noise).
  c.kf_inertia = model::mass_matrix(nominal, model::Vec8::Zero(), false).diagonal();
  c.kf_accel_noise = profile.estimator.kf_accel_noise;
  c.kf_disturbance_noise = profile.estimator.kf_disturbance_noise;
  c.kf_measurement_std = profile.estimator.kf_measurement_std;
  return c;
}

ControllerDesign::ControllerDesign(const ControllerProfile& profile,
                                   const model::VehicleParams& nominal)
    : profile_(profile), vehicle_(nominal) {
  if (!(profile_.period_s > 0.0)) throw std::invalid_argument("controller: period must be > 0");
  if (profile_.constraints.instant_count < 1 ||
      profile_.constraints.instant_count > kMaxConstraintInstants) {
    throw std::invalid_argument("controller: bad number of constraint instants");
  }
  for (int i = 0; i < kAxisCount; ++i) {
    axes_[static_cast<std::size_t>(i)] =
        AxisMpc(profile_.axes[static_cast<std::size_t>(i)].mpc, profile_.period_s,
                profile_.constraints, profile_.actuator_model.axis_lag_s(i));
  }
  rigid_inertia_ = model::mass_matrix(vehicle_, model::Vec8::Zero(), false).diagonal();
  estimator_ = control::estimator_config(profile_, vehicle_);
  estimation::validate_estimator_config(estimator_);
  qp_options_.max_sweeps = profile_.constraints.max_sweeps;
  qp_options_.tolerance = profile_.constraints.tolerance;
  qp_options_.warm_start = true;
  // eq. (17) is applied block-wise: check that B6 is block diagonal for this vehicle.
  const model::Mat86 b = model::input_matrix(vehicle_, model::Vec8::Zero());
  if (b.block<4, 2>(2, 4).norm() > 1e-12 || b.block<2, 4>(6, 0).norm() > 1e-12) {
    throw std::invalid_argument("controller: B6 is not block diagonal for this vehicle");
  }
}

model::Vec8 ControllerDesign::nominal_inertia() const {
  model::Vec8 v;
  for (int i = 0; i < kAxisCount; ++i)
    v(i) = profile_.axes[static_cast<std::size_t>(i)].nominal_inertia;
  return v;
}

model::Vec8 ControllerDesign::dob_bandwidth() const {
  model::Vec8 v;
  for (int i = 0; i < kAxisCount; ++i)
    v(i) = profile_.axes[static_cast<std::size_t>(i)].dob_bandwidth;
  return v;
}

template <class XErr, class K, class EtaGain, class RowGain>
AxisSolve ControllerDesign::solve(const AxisMpc& a, const XErr& x_err, const K& k,
                                  const EtaGain& eta_gain, const RowGain& rows_gain, double u_prev,
                                  double lo, double hi, bool bounded,
                                  HildrethWorkspace& work) const {
  AxisSolve s;
  s.rate = -k.dot(x_err);  // = L(0)^T η0
  if (!bounded || !profile_.constraints.enabled) return s;
  const int n = a.instants;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, AxisMpc::kMaxRows, 1> gamma(2 * n);
  gamma.head(n).setConstant(hi - u_prev);
  gamma.tail(n).setConstant(u_prev - lo);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, AxisMpc::kMaxRows, 1> m_eta0(2 * n);
  m_eta0.noalias() = rows_gain * x_err;
  bool feasible = true;
  for (int i = 0; i < 2 * n; ++i) feasible = feasible && m_eta0(i) <= gamma(i);
  if (feasible) return s;
  AxisMpc::EtaVector eta(a.design.params.terms);
  eta.noalias() = eta_gain * x_err;
  s.qp = hildreth_solve(a.omega_inv, a.rows, a.h, m_eta0, gamma, eta, work, qp_options_);
  if (eta.allFinite()) s.rate = a.l0.dot(eta);
  if (s.qp.converged && eta.allFinite()) return s;
  // Not converged within the sweep limit: keep the best iterate but enforce the τ = 0 row
  // exactly (u_k in [lo, hi]), which is what the plant receives.
  s.fallback = true;
  s.rate = std::clamp(s.rate, (lo - u_prev) / profile_.period_s, (hi - u_prev) / profile_.period_s);
  return s;
}

AxisSolve ControllerDesign::solve_axis(int q_index, const Eigen::Vector3d& x_err, double u_prev,
                                       double lo, double hi, bool bounded,
                                       HildrethWorkspace& work) const {
  const AxisMpc& a = axes_[static_cast<std::size_t>(q_index)];
  return solve(a, x_err, a.k_mpc, a.eta_gain, a.rows_gain, u_prev, lo, hi, bounded, work);
}

AxisSolve ControllerDesign::solve_axis(int q_index, const Eigen::Vector4d& x_err, double u_prev,
                                       double lo, double hi, bool bounded,
                                       HildrethWorkspace& work) const {
  const AxisMpc& a = axes_[static_cast<std::size_t>(q_index)];
  return solve(a, x_err, a.k_mpc4, a.eta_gain4, a.rows_gain4, u_prev, lo, hi, bounded, work);
}

Controller::Controller(const ControllerProfile& profile, const model::VehicleParams& nominal)
    : Controller(std::make_shared<const ControllerDesign>(profile, nominal)) {}

Controller::Controller(std::shared_ptr<const ControllerDesign> design)
    : design_(std::move(design)),
      estimator_(design_->estimator_config()),
      dob_(design_->nominal_inertia(), design_->dob_bandwidth(), design_->profile().period_s) {
  for (HildrethWorkspace& w : qp_work_) {
    w.k.resize(kMaxQpConstraints);
    w.lambda.setZero(kMaxQpConstraints);
    w.correction.resize(kMaxQpVariables);
  }
  const ActuatorModelSettings& am = design_->profile().actuator_model;
  actuator_model_ = am.any();
  delay_ = am.loop_delay_periods;
  const double ts = design_->profile().period_s;
  // Exact step of dy/dt = (u - y)/T, as the plant's (docs/model.md §16.1): y += (u - y)(1 -
  // e^{-Ts/T}).
  const auto factor = [ts](double tau) { return tau > 0.0 ? 1.0 - std::exp(-ts / tau) : 1.0; };
  for (int j = 0; j < 6; ++j) lag_factor_(j) = factor(j < 4 ? am.rotor_lag_s : am.servo_lag_s);
  for (int i = 0; i < kAxisCount; ++i) axis_lag_factor_(i) = factor(am.axis_lag_s(i));
}

StartState start_state(const ControllerDesign& design, const model::Vec8& q0) {
  const model::VehicleParams& v = design.nominal_vehicle();
  const ConstraintSettings& c = design.profile().constraints;
  // Gravity of the nominal vehicle at q0 and the allocation that balances it (at hover with the
  // arm hanging: m_tot g / 4 per rotor, zero joint torque).
  const model::Vec8 g0 = model::gravity_vector(v, q0, false);
  const model::Mat86 b0 = model::input_matrix(v, q0);
  StartState s;
  s.q0 = q0;
  s.u = allocate(make_allocation(b0), g0).cwiseMax(c.u_min).cwiseMin(c.u_max);
  s.tau = b0 * s.u;
  return s;
}

void Controller::reset(const model::Vec8& q0) {
  const StartState s = start_state(*design_, q0);
  const model::Vec6& u0 = s.u;
  tau_applied_ = s.tau;
  estimator_.reset(q0, tau_applied_);
  dob_.reset(model::Vec8::Zero(), tau_applied_);
  u_mpc_.setZero();
  for (HildrethWorkspace& w : qp_work_) w.lambda.setZero();
  u_lagged_ = u0;
  a_model_.setZero();
  for (model::Vec6& v : u_line_) v = u0;
  for (model::Vec8& v : a_line_) v.setZero();
  line_head_ = 0;
  heading_authority_ = 1.0;
  yaw_applied_ = 0.0;
  saturated_steps_ = 0;
  out_ = ControllerOutput{};
  out_.u = u0;
  out_.u_unclipped = u0;
  out_.q_hat = q0;
  out_.tau_dis_hat = tau_applied_;
  out_.tau_des = tau_applied_;
  initialized_ = true;
}

const ControllerOutput& Controller::step(const ControllerInput& in) {
  return step_from(in, nullptr);
}

const ControllerOutput& Controller::step(const ControllerInput& in,
                                         const estimation::StateEstimate& estimate) {
  return step_from(in, &estimate);
}

const ControllerOutput& Controller::step_from(const ControllerInput& in,
                                              const estimation::StateEstimate* external) {
  const ControllerDesign& d = *design_;
  const ControllerProfile& p = d.profile();
  const ConstraintSettings& c = p.constraints;
  if (!initialized_) reset(in.q_measured - p.estimator.measurement_bias);

  // 1. Estimator (q̂, q̇̂) with the generalized force of the last applied command; or the one
  //    the estimator service computed the same way (runtime::EstimatorNode).
  const estimation::StateEstimate& est =
      external != nullptr ? *external : estimator_.update(in.q_measured, tau_applied_);
  const model::Vec8& q = est.q;
  const model::Vec8& qd = est.qd;
  // docs/control.md §10.2: the estimate is of the state the delayed measurement saw; the state
  // the new command will meet is that one moved on by the accelerations the last N commands
  // were modelled to give (exact for piecewise-constant acceleration).
  const bool predict = actuator_model_ && delay_ > 0;
  if (predict) {
    const double ts = p.period_s;
    q_pred_ = q;
    qd_pred_ = qd;
    for (int j = 0; j < delay_; ++j) {
      const model::Vec8& acc = a_line_[static_cast<std::size_t>((line_head_ + j) % delay_)];
      q_pred_ += ts * qd_pred_ + (0.5 * ts * ts) * acc;
      qd_pred_ += ts * acc;
    }
  }
  const model::Vec8& qm = predict ? q_pred_ : q;  // what the MPCs see
  const model::Vec8& qdm = predict ? qd_pred_ : qd;

  // 2. DOb, fed with the force the last (saturated) command produced: anti-windup, and actuator
  //    faults appear in τ̂_dis (the passive fault tolerance).
  const model::Vec8& tau_dis = dob_.update(qd, tau_applied_);

  // Nominal B(q̂) and the allocation blocks at the estimated attitude.
  const model::Mat86 b = model::input_matrix(d.nominal_vehicle(), q);
  const Allocation alloc = make_allocation(b);
  const model::Vec8 mn = d.nominal_inertia();

  // 3. Per-axis bounds on u_mpc from the actuator limits (docs/control.md, "Constraints").
  std::array<double, kAxisCount> lo{}, hi{};
  std::array<bool, kAxisCount> bounded{};
  lo.fill(-kInf);
  hi.fill(kInf);
  bounded.fill(false);
  if (c.enabled) {
    // Rotors: F = A w with w = [f_z, τ_ψ, τ_θ, τ_φ]. Reference point: every axis keeps its last
    // u_mpc with the current DOb estimate. Axis k may move F_j by its share of the margin.
    Eigen::Vector4d wbar;
    for (int k = 0; k < 4; ++k) {
      const int qi = kRotorAxes[static_cast<std::size_t>(k)];
      wbar(k) = mn(qi) * u_mpc_(qi) + tau_dis(qi);
    }
    // docs/control.md §9.5: with heading given up, the reference point is the yaw torque the
    // allocation applies, so that the other axes see the room that giving it up made.
    if (heading_authority_ < 1.0) wbar(1) = yaw_applied_;
    const Eigen::Vector4d fbar = alloc.rotor_inverse * wbar;
    for (int k = 0; k < 4; ++k) {
      const int qi = kRotorAxes[static_cast<std::size_t>(k)];
      const double share = c.rotor_share[static_cast<std::size_t>(k)];
      double dlo = -kInf, dhi = kInf;
      for (int j = 0; j < 4; ++j) {
        const double a = alloc.rotor_inverse(j, k);
        if (std::abs(a) < 1e-12) continue;
        // Margins clipped at zero: an axis may use its share of the room left but is never
        // made to repair a rotor that is already beyond its limit at the reference point
        // (through a small coefficient that would take a huge move; the DOb sees the saturated
        // force and the last guard clips). So Δ = 0 is always feasible.
        const double down = share * std::min(0.0, c.u_min(j) - fbar(j));
        const double up = share * std::max(0.0, c.u_max(j) - fbar(j));
        if (a > 0.0) {
          dlo = std::max(dlo, down / a);
          dhi = std::min(dhi, up / a);
        } else {
          dlo = std::max(dlo, up / a);
          dhi = std::min(dhi, down / a);
        }
      }
      lo[static_cast<std::size_t>(qi)] = u_mpc_(qi) + dlo / mn(qi);
      hi[static_cast<std::size_t>(qi)] = u_mpc_(qi) + dhi / mn(qi);
      bounded[static_cast<std::size_t>(qi)] = true;
    }
    // Servos: τ_j = Kτ_j u_j exactly, so (Kτ u_min - τ̂)/Mn ≤ u_mpc ≤ (Kτ u_max - τ̂)/Mn.
    for (int j = 0; j < 2; ++j) {
      const int qi = model::kTheta1 + j;
      const double kt = alloc.servo_gain(j);
      const double t1 = kt * c.u_min(4 + j), t2 = kt * c.u_max(4 + j);
      lo[static_cast<std::size_t>(qi)] = (std::min(t1, t2) - tau_dis(qi)) / mn(qi);
      hi[static_cast<std::size_t>(qi)] = (std::max(t1, t2) - tau_dis(qi)) / mn(qi);
      bounded[static_cast<std::size_t>(qi)] = true;
    }
    // x, y: optional tilt bound |f_x|, |f_y| ≤ tan(tilt) f_z (the horizontal forces act only
    // through the attitude reference of eq. 16).
    if (c.tilt_limit_rad > 0.0) {
      const double fz = std::max(wbar(0), 0.0);
      const double flim = std::tan(c.tilt_limit_rad) * fz;
      for (int qi : {model::kX, model::kY}) {
        lo[static_cast<std::size_t>(qi)] = (-flim - tau_dis(qi)) / mn(qi);
        hi[static_cast<std::size_t>(qi)] = (flim - tau_dis(qi)) / mn(qi);
        bounded[static_cast<std::size_t>(qi)] = true;
      }
    }
  }

  ControllerOutput& o = out_;
  o.active_constraints = 0;
  o.qp_iterations = 0;
  o.constrained_axes = 0;
  o.qp_fallbacks = 0;
  model::Vec8 u_new = u_mpc_;
  model::Vec8 tau_des;
  auto run_axis = [&](int qi, double r, double rd, double rdd) {
    const std::size_t i = static_cast<std::size_t>(qi);
    // x = [u_mpc(t - Ts); q̇̂; q̂] (docs/control.md §2.3), x_s = [q̈_r; q̇_r; q_r] or [0; 0; q_r].
    AxisSolve s;
    if (d.axis(qi).states == 4) {
      // docs/control.md §10.1: x = [u_mpc(t - Ts); a; q̇; q], a the modelled lagged acceleration.
      const Eigen::Vector4d x_err(u_mpc_(qi) - rdd, a_model_(qi) - rdd, qdm(qi) - rd, qm(qi) - r);
      s = d.solve_axis(qi, x_err, u_mpc_(qi), lo[i], hi[i], bounded[i], qp_work_[i]);
    } else {
      const Eigen::Vector3d x_err(u_mpc_(qi) - rdd, qdm(qi) - rd, qm(qi) - r);
      s = d.solve_axis(qi, x_err, u_mpc_(qi), lo[i], hi[i], bounded[i], qp_work_[i]);
    }
    o.active_constraints += s.qp.active;
    o.qp_iterations += s.qp.sweeps;
    o.constrained_axes += s.qp.sweeps > 0 ? 1 : 0;
    o.qp_fallbacks += s.fallback ? 1 : 0;
    // docs/control.md §2.3: u_mpc,k = u_mpc,k-1 + Ts u̇_k.
    u_new(qi) = u_mpc_(qi) + p.period_s * s.rate;
    tau_des(qi) = mn(qi) * u_new(qi) + tau_dis(qi);  // τ = Mn u_mpc + τ̂_dis (eq. 9-12)
  };

  // 4. ζ loop [x y z ψ θ1 θ2].
  for (std::size_t j = 0; j < kZetaAxes.size(); ++j) {
    const int qi = kZetaAxes[j];
    const double rd = p.feedforward ? in.zeta_ref_d(static_cast<Eigen::Index>(j)) : 0.0;
    const double rdd = p.feedforward ? in.zeta_ref_dd(static_cast<Eigen::Index>(j)) : 0.0;
    double r = in.zeta_ref(static_cast<Eigen::Index>(j));
    if (qi == model::kPsi) r = nearest_heading_reference(r, qm(model::kPsi));
    run_axis(qi, r, rd, rdd);
  }

  // 5. eq. (16): the σ references from the position loop's force request.
  const AttitudeReference att =
      attitude_reference(tau_des(model::kX), tau_des(model::kY), tau_des(model::kZ),
                         qm(model::kPsi), p.attitude_reference);

  // 6. σ loop [θ φ].
  run_axis(model::kTheta, att.theta, 0.0, 0.0);
  run_axis(model::kPhi, att.phi, 0.0, 0.0);

  // 7. eq. (17) and the last guard. docs/control.md §9.5: with the profile's `degradation`, a
  //    rotor request outside the rotor limits for engage_after_s in a row gives up yaw torque
  //    first; the authority returns at 1 / heading_return_s. Within the limits at full
  //    authority, eq. (17) exactly.
  model::Vec6 u_alloc = allocate(alloc, tau_des);
  if (p.degradation.give_up_heading) {
    const Eigen::Vector4d f_min = c.u_min.head<4>(), f_max = c.u_max.head<4>();
    const Eigen::Vector4d f = u_alloc.head<4>();
    const bool room = (f.array() >= f_min.array()).all() && (f.array() <= f_max.array()).all();
    saturated_steps_ = room ? 0 : saturated_steps_ + 1;
    out_.rotors_saturated = !room;
    const bool lasting = saturated_steps_ * p.period_s >= p.degradation.engage_after_s - 1e-12;
    if ((!room && lasting) || heading_authority_ < 1.0) {
      const double cap =
          std::min(1.0, heading_authority_ + p.period_s / p.degradation.heading_return_s);
      HeadingChoice h;  // full authority, the request's own yaw torque
      h.yaw_torque = tau_des(model::kPsi);
      if (!room || cap < 1.0) {
        const Eigen::Vector4d w(tau_des(model::kZ), tau_des(model::kPsi), tau_des(model::kTheta),
                                tau_des(model::kPhi));
        h = choose_yaw_torque(alloc, w, f_min, f_max, cap);
      }
      u_alloc = allocate_with_yaw_torque(alloc, tau_des, h.yaw_torque);
      heading_authority_ = h.authority;
      yaw_applied_ = h.yaw_torque;
    }
  }
  const model::Vec6 u_cmd = u_alloc.cwiseMax(c.u_min).cwiseMin(c.u_max);
  const bool clipped = (u_cmd - u_alloc).cwiseAbs().maxCoeff() > 0.0;

  u_mpc_ = u_new;
  if (!actuator_model_) {
    tau_applied_.noalias() = b * u_cmd;  // nominal B: what the command should produce
  } else {
    // docs/control.md §10.1: the force the rotors and servos are modelled to give (one nominal
    // first-order lag each), then delayed by the known loop delay so that the estimator and the
    // DOb compare it with the measurement it produced.
    u_lagged_ += (u_cmd - u_lagged_).cwiseProduct(lag_factor_);
    a_model_ += (u_new - a_model_).cwiseProduct(axis_lag_factor_);
    model::Vec6 fed = u_lagged_;
    if (delay_ > 0) {
      const std::size_t h = static_cast<std::size_t>(line_head_);
      std::swap(fed, u_line_[h]);  // the lagged command of N steps ago
      a_line_[h] = a_model_;
      line_head_ = (line_head_ + 1) % delay_;
    }
    tau_applied_.noalias() = b * fed;
  }

  o.t = in.t;
  o.measurement_seq = in.measurement_seq;
  o.u = u_cmd;
  o.u_unclipped = u_alloc;
  o.q_hat = q;
  o.qd_hat = qd;
  o.tau_dis_hat = tau_dis;
  o.qdd_des = u_new;
  o.tau_des = tau_des;
  o.theta_ref = att.theta;
  o.phi_ref = att.phi;
  o.clipped = clipped;
  if (clipped) ++o.clip_count;
  o.heading_authority = heading_authority_;
  if (heading_authority_ < 1.0) ++o.heading_degraded_count;
  ++o.step_count;
  return o;
}

}  // namespace amsys::control
