#pragma once

#include <Eigen/Core>

#include "amsys/model/types.hpp"

// Disturbance observer of the inner loop (paper eqs. 8-12, docs/control.md §2.2), one
// first-order filter Q_i = g_i/(s + g_i) per generalized coordinate:
//   τ̂_dis = Q (τ - Mn s q̇) = Q (τ + Mn g q̇) - Mn g q̇          (no explicit q̈ needed)
// discretised exactly for a zero-order-hold input. The ζ loop [x y z ψ θ1 θ2] and the σ loop
// [θ φ] are the same filter with different (Mn, g) per axis, so one object holds all 8 axes.
namespace amsys::control {

class DisturbanceObserver {
 public:
  DisturbanceObserver() = default;
  // nominal_inertia = diag(Mn), bandwidth = diag(P) (rad/s), period_s = Ts.
  DisturbanceObserver(const model::Vec8& nominal_inertia, const model::Vec8& bandwidth,
                      double period_s);

  // Bumpless start: the first estimate equals tau0 (e.g. the hover generalized force) when the
  // velocity stays at qd0.
  void reset(const model::Vec8& qd0, const model::Vec8& tau0);

  // One sample: qd_hat is the velocity estimate of this sample, tau_applied_last the
  // generalized force produced by the last applied (saturated) command. Returns τ̂_dis.
  const model::Vec8& update(const model::Vec8& qd_hat, const model::Vec8& tau_applied_last);

  const model::Vec8& estimate() const { return estimate_; }
  const model::Vec8& nominal_inertia() const { return mn_; }
  const model::Vec8& bandwidth() const { return g_; }

 private:
  model::Vec8 mn_ = model::Vec8::Ones();
  model::Vec8 g_ = model::Vec8::Ones();
  model::Vec8 a_ = model::Vec8::Zero();  // e^{-g Ts}
  model::Vec8 z_ = model::Vec8::Zero();  // filter state Q (τ + Mn g q̇)
  model::Vec8 estimate_ = model::Vec8::Zero();
};

}  // namespace amsys::control
