// Loop margins at the actuator input (common/control/analysis): the state-space break agrees with
// the axis loop's transfer function written out by hand, and the delay margin is a delay that the
// loop just tolerates.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "amsys/control/analysis.hpp"

using namespace amsys;

namespace {

// L(s) = -τ_c / τ_p of one axis: plant M s² q = τ_p; controller u = -(K1 s + K2) q / (s + K0),
// DOb z = g Mn u / s, τ_c = Mn u + z - Mn g s q.
std::complex<double> axis_return_ratio(double m, double mn, double g, const Eigen::RowVector3d& k,
                                       double w) {
  const std::complex<double> s(0.0, w);
  const std::complex<double> u_per_q = -(k(1) * s + k(2)) / (s + k(0));
  const std::complex<double> tau_per_q = mn * u_per_q * (1.0 + g / s) - mn * g * s;
  return -tau_per_q / (m * s * s);
}

}  // namespace

TEST(LoopMargins, AxisBreakAgreesWithTheTransferFunction) {
  struct Case {
    double m, mn, g;
    Eigen::RowVector3d k;
  };
  const Case cases[] = {{0.0143, 0.016, 60.0, Eigen::RowVector3d(60, 1200, 8000)},
                        {1.35, 1.2, 2.4, Eigen::RowVector3d(12.01, 48.06, 64.16)},
                        {0.002, 0.005, 100.0, Eigen::RowVector3d(60, 1200, 8000)}};
  for (const Case& c : cases) {
    const Eigen::Matrix4d loop = control::axis_loop_matrix(c.m, c.mn, c.g, c.k);
    const control::LoopMargins mg = control::loop_margins(loop, 1, c.m);
    ASSERT_TRUE(std::isfinite(mg.gain_crossover_rad_s));
    const std::complex<double> l = axis_return_ratio(c.m, c.mn, c.g, c.k, mg.gain_crossover_rad_s);
    EXPECT_NEAR(std::abs(l), 1.0, 1e-6);
    const double pm = std::remainder(std::arg(l) + std::numbers::pi, 2 * std::numbers::pi);
    EXPECT_NEAR(mg.phase_margin_deg, pm * 180 / std::numbers::pi, 1e-6);
    EXPECT_NEAR(mg.delay_margin_s, pm / mg.gain_crossover_rad_s, 1e-9);
    EXPECT_GT(mg.phase_margin_deg, 0.0);  // the designs are stable
    // A delay of the margin turns L e^{-jωT} to -1 at the crossover: the loop's edge.
    const std::complex<double> delayed =
        l * std::exp(std::complex<double>(0, -mg.gain_crossover_rad_s * mg.delay_margin_s));
    EXPECT_NEAR(delayed.real(), -1.0, 1e-6);
    EXPECT_NEAR(delayed.imag(), 0.0, 1e-6);
  }
}

TEST(LoopMargins, HigherGainLowersTheDelayMargin) {
  const Eigen::RowVector3d k(60, 1200, 8000);
  const auto dm = [&](double mn) {
    return control::loop_margins(control::axis_loop_matrix(0.002, mn, 100.0, k), 1, 0.002)
        .delay_margin_s;
  };
  // Mn above the true inertia raises the loop gain: the crossover moves up, the margin down.
  EXPECT_LT(dm(0.005), dm(0.002));
  EXPECT_LT(dm(0.002), dm(0.001));
}
