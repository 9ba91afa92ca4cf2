// Cost of the model on the control path: one dynamics evaluation and one RK4 plant step.
#include <benchmark/benchmark.h>

#include "amsys/model/dynamics.hpp"
#include "amsys/model/plant.hpp"

using namespace amsys::model;

namespace {

Vec8 test_q() {
  return (Vec8() << 0.1, 0.2, 1.0, 0.3, 0.2, -0.1, 0.4, -0.3).finished();
}
Vec8 test_qd() {
  return (Vec8() << 0.1, -0.2, 0.3, 0.5, -0.4, 0.6, 1.0, -2.0).finished();
}

// What a model-based controller needs per period: M, C q', G and B.
void BM_DynamicsTermsMCqdGB(benchmark::State& state) {
  const VehicleParams& p = default_vehicle_params();
  Vec8 q = test_q();
  const Vec8 qd = test_qd();
  for (auto _ : state) {
    q[kPsi] += 1e-9;
    const Mat8 m = mass_matrix(p, q, true);
    const Vec8 cqd = coriolis_vector(p, q, qd, true);
    const Vec8 g = p.g * m.row(kZ).transpose();
    const Mat86 b = input_matrix(p, q);
    benchmark::DoNotOptimize(m);
    benchmark::DoNotOptimize(cqd);
    benchmark::DoNotOptimize(g);
    benchmark::DoNotOptimize(b);
  }
}
BENCHMARK(BM_DynamicsTermsMCqdGB);

// Everything evaluate_dynamics gives, including the full 8x8 Christoffel C and M_dot.
void BM_EvaluateDynamicsFullC(benchmark::State& state) {
  const VehicleParams& p = default_vehicle_params();
  Vec8 q = test_q();
  const Vec8 qd = test_qd();
  DynamicsTerms t;
  for (auto _ : state) {
    q[kPsi] += 1e-9;
    evaluate_dynamics(p, q, qd, true, ActuatorGains{}, t);
    benchmark::DoNotOptimize(t);
  }
}
BENCHMARK(BM_EvaluateDynamicsFullC);

void BM_ForwardDynamics(benchmark::State& state) {
  const VehicleParams& p = default_vehicle_params();
  Vec8 q = test_q();
  const Vec8 qd = test_qd();
  const Vec6 u = hover_inputs(p, true);
  for (auto _ : state) {
    q[kPsi] += 1e-9;
    benchmark::DoNotOptimize(forward_dynamics(p, q, qd, u, true));
  }
}
BENCHMARK(BM_ForwardDynamics);

// The plant's form (docs/model.md §8.1): constants made once, N u held, B(q) u formed inside.
void BM_ForwardDynamicsNu(benchmark::State& state) {
  const VehicleParams& p = default_vehicle_params();
  const DynamicsConstants c = dynamics_constants(p);
  Vec8 q = test_q();
  const Vec8 qd = test_qd();
  const Vec8 n_u = input_matrix_n(p) * hover_inputs(p, true);
  for (auto _ : state) {
    q[kPsi] += 1e-9;
    benchmark::DoNotOptimize(forward_dynamics_nu(c, q, qd, n_u, Vec3::Zero(), Vec3::Zero(), true));
  }
}
BENCHMARK(BM_ForwardDynamicsNu);

// One 1 ms plant step: clip, faults, RK4 (four forward dynamics), measurement noise.
void BM_PlantStepRk4(benchmark::State& state) {
  PlantOptions o;
  o.substeps = static_cast<int>(state.range(0));
  PlantCore plant(default_vehicle_params(), o);
  FaultSpec f;
  f.loss = 0.3;
  plant.inject_fault(f);
  const Vec6 u = hover_inputs(default_vehicle_params(), false);
  for (auto _ : state) {
    benchmark::DoNotOptimize(plant.step(u));
    if (plant.last().seq % 20000 == 0) plant.reset(o.q0);
  }
}
BENCHMARK(BM_PlantStepRk4)->Arg(1)->Arg(4);

}  // namespace

BENCHMARK_MAIN();
