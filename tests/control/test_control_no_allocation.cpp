// The 1 kHz controller step must not touch the heap (docs/architecture.md, "Conventions"):
// estimator, DOb, both MPCs with their QPs, eq. (16), eq. (17), constrained or not.
#include <gtest/gtest.h>

#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"

#include "../util/counting_allocator.hpp"

using amsys::test::g_allocations;
using amsys::test::g_counting;

using namespace amsys;

TEST(NoAllocation, ControllerStepDoesNotAllocateConstrainedOrNot) {
  for (const char* name : {"tuned", "paper", "robust"}) {
    const control::ControllerProfile p =
        control::load_controller_profile(AMSYS_CONTROLLER_YAML, name);
    control::Controller ctl(p, model::default_vehicle_params());
    model::Vec8 q0;
    q0 << 0, 0, 1, 0, 0, 0, 0, 0;
    ctl.reset(q0);
    control::ControllerInput in;
    in.q_measured = q0;
    in.zeta_ref << 0.5, -0.3, 3.0, 0.4, 0.8, -0.6;  // far away: every QP engages
    in.zeta_ref_d.setConstant(0.2);
    in.zeta_ref_dd.setConstant(0.1);
    int constrained = 0;
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 500; ++k) {
      in.t = k * 1e-3;
      in.q_measured(2) = 1.0 + 1e-4 * k;
      const control::ControllerOutput& o = ctl.step(in);
      constrained += o.qp_iterations > 0 ? 1 : 0;
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << name;
    EXPECT_GT(constrained, 0) << name;
  }
}
