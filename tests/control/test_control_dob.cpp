// Disturbance observer (paper eqs. 8-12, docs/control.md §2.2).
#include <gtest/gtest.h>

#include <cmath>

#include "amsys/control/disturbance_observer.hpp"

using amsys::control::DisturbanceObserver;
using amsys::model::Vec8;

namespace {

// Double integrator M q̈ = τ - d per axis, integrated exactly for a zero-order-hold τ.
struct DoubleIntegrator {
  Vec8 m, d, q = Vec8::Zero(), qd = Vec8::Zero();
  void step(const Vec8& tau, double ts) {
    const Vec8 acc = (tau - d).cwiseQuotient(m);
    q += qd * ts + 0.5 * acc * ts * ts;
    qd += acc * ts;
  }
};

}  // namespace

TEST(DisturbanceObserver, ConstantDisturbanceEstimateConvergesAsExpMinusGt) {
  const double ts = 1e-3;
  Vec8 bandwidth;
  bandwidth << 2.4, 2.4, 14.5, 0.695, 1.3, 0.76, 19.5, 4.5;  // Table 1 (P_ζ, P_σ)
  Vec8 mn;
  mn << 1.2, 1.2, 2.0, 0.5, 0.5, 0.5, 0.005, 0.005;
  DoubleIntegrator plant{mn, Vec8::LinSpaced(8, 0.5, 4.0)};  // M = Mn, constant d
  DisturbanceObserver dob(mn, bandwidth, ts);
  dob.reset(Vec8::Zero(), Vec8::Zero());
  Vec8 tau = Vec8::Zero();
  double worst = 0.0;
  const int steps = 20000;  // 20 s: > 13 time constants of the slowest axis
  for (int k = 1; k <= steps; ++k) {
    plant.step(tau, ts);
    const Vec8& est = dob.update(plant.qd, tau);  // exact velocity
    const double t = k * ts;
    for (int i = 0; i < 8; ++i) {
      const double normalised = (plant.d(i) - est(i)) / plant.d(i);
      worst = std::max(worst, std::abs(normalised - std::exp(-bandwidth(i) * t)));
    }
    tau = est;  // cancel the estimate: the error then decays on its own
  }
  EXPECT_LT(worst, 0.01);  // discretisation only: O(g Ts) relative
  EXPECT_LT((dob.estimate() - plant.d).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(DisturbanceObserver, BumplessStartHoldsTheInitialForce) {
  const double ts = 1e-3;
  DisturbanceObserver dob(Vec8::Constant(0.5), Vec8::Constant(10.0), ts);
  Vec8 tau0 = Vec8::Zero();
  tau0(2) = 11.772;  // hover weight on z
  dob.reset(Vec8::Zero(), tau0);
  for (int k = 0; k < 100; ++k) dob.update(Vec8::Zero(), tau0);
  EXPECT_LT((dob.estimate() - tau0).norm(), 1e-12);
}

TEST(DisturbanceObserver, ClosedLoopStepHasNoSteadyStateErrorUnderConstantDisturbance) {
  // M = Mn (docs/control.md §2.2): with a PD outer loop on q̈_des the DOb removes the offset.
  const double ts = 1e-3;
  const Vec8 mn = Vec8::Constant(1.2);
  DoubleIntegrator plant{mn, Vec8::Constant(3.0)};
  DisturbanceObserver dob(mn, Vec8::Constant(15.0), ts);
  dob.reset(Vec8::Zero(), Vec8::Zero());
  Vec8 tau = Vec8::Zero();
  for (int k = 0; k < 10000; ++k) {
    plant.step(tau, ts);
    const Vec8& est = dob.update(plant.qd, tau);
    const Vec8 qdd_des = -16.0 * (plant.q - Vec8::Ones()) - 8.0 * plant.qd;
    tau = mn.cwiseProduct(qdd_des) + est;
  }
  EXPECT_LT((plant.q - Vec8::Ones()).cwiseAbs().maxCoeff(), 1e-6);
}
