#include "amsys/control/disturbance_observer.hpp"

#include <cmath>
#include <stdexcept>

namespace amsys::control {

DisturbanceObserver::DisturbanceObserver(const model::Vec8& nominal_inertia,
                                         const model::Vec8& bandwidth, double period_s)
    : mn_(nominal_inertia), g_(bandwidth) {
  if (!(period_s > 0.0)) throw std::invalid_argument("DisturbanceObserver: period must be > 0");
  for (int i = 0; i < 8; ++i) {
    if (!(mn_(i) > 0.0) || !(g_(i) > 0.0)) {
      throw std::invalid_argument("DisturbanceObserver: Mn and bandwidth must be positive");
    }
    a_(i) = std::exp(-g_(i) * period_s);
  }
}

void DisturbanceObserver::reset(const model::Vec8& qd0, const model::Vec8& tau0) {
  // docs/control.md §2.2: z_0 = τ_hover + Mn g q̇_0, so that τ̂_dis starts at τ_hover.
  z_ = tau0 + mn_.cwiseProduct(g_).cwiseProduct(qd0);
  estimate_ = tau0;
}

const model::Vec8& DisturbanceObserver::update(const model::Vec8& qd_hat,
                                               const model::Vec8& tau_applied_last) {
  // docs/control.md §2.2: z_k = a z_{k-1} + (1 - a)(τ_{k-1} + Mn g q̇̂_k);  τ̂_k = z_k - Mn g q̇̂_k.
  // Using the last applied τ avoids an algebraic loop and gives anti-windup when u saturated.
  const model::Vec8 mg_qd = mn_.cwiseProduct(g_).cwiseProduct(qd_hat);
  z_ = a_.cwiseProduct(z_) + (model::Vec8::Ones() - a_).cwiseProduct(tau_applied_last + mg_qd);
  estimate_ = z_ - mg_qd;
  return estimate_;
}

}  // namespace amsys::control
