// Cost of one controller step (estimator + DOb + both constrained MPCs + eq. 16 + eq. 17 + last
// guard) inside a closed loop with the model's plant; only the controller step is timed. Each
// benchmark reports the median and the 99th percentile of single steps (counters median_ns,
// p99_ns) besides Google Benchmark's mean, and the share of steps whose QPs had to act.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/model/plant.hpp"

using namespace amsys;

namespace {

std::string controller_file() {
  const char* env = std::getenv("AMSYS_CONTROLLER_YAML");
  return env != nullptr ? env : AMSYS_CONTROLLER_YAML;
}

double percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// mode 0: hover with the paper's noise (constraints rarely touched);
// mode 1: the z reference jumps ±1.2 m and the joints ±0.8 rad every 0.4 s, so the rotor and
//         servo bounds bind: the QPs act on a large share of the steps.
void run(benchmark::State& state, const char* profile_name, int mode) {
  const control::ControllerProfile profile =
      control::load_controller_profile(controller_file(), profile_name);
  const model::VehicleParams& v = model::default_vehicle_params();
  model::PlantOptions po;
  po.noise = mode == 0;
  po.dt = profile.period_s;
  model::PlantCore plant(v, po);
  control::Controller ctl(profile, v);
  control::ControllerInput in;
  std::vector<double> all, constrained;
  all.reserve(1 << 20);
  constrained.reserve(1 << 20);
  long steps = 0, acting = 0, sweeps = 0, fallbacks = 0;
  for (auto _ : state) {
    const model::PlantSample& y = plant.last();
    in.t = y.t;
    in.measurement_seq = y.seq;
    in.q_measured = y.q_measured;
    in.zeta_ref << 0, 0, 1, 0, 0, 0;
    if (mode == 1 && (steps / 400) % 2 == 1) {
      in.zeta_ref(2) += 1.2;
      in.zeta_ref(4) = 0.8;
      in.zeta_ref(5) = -0.8;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const control::ControllerOutput& out = ctl.step(in);
    const auto t1 = std::chrono::steady_clock::now();
    const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
    state.SetIterationTime(ns * 1e-9);
    all.push_back(ns);
    if (out.qp_iterations > 0) {
      constrained.push_back(ns);
      ++acting;
    }
    sweeps += out.qp_iterations;
    fallbacks += out.qp_fallbacks;
    ++steps;
    plant.step(out.u);
    if (steps % 20000 == 0) {  // keep the scene repeatable over long runs
      plant.reset(po.q0);
      ctl = control::Controller(ctl.shared_design());
    }
  }
  state.counters["median_ns"] = percentile(all, 0.5);
  state.counters["p99_ns"] = percentile(all, 0.99);
  state.counters["qp_active_share"] = steps > 0 ? static_cast<double>(acting) / steps : 0.0;
  state.counters["sweeps_per_step"] = steps > 0 ? static_cast<double>(sweeps) / steps : 0.0;
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
  if (!constrained.empty()) {
    state.counters["median_qp_ns"] = percentile(constrained, 0.5);
    state.counters["p99_qp_ns"] = percentile(constrained, 0.99);
  }
}

void BM_ControllerStep_TunedHoverNoise(benchmark::State& s) {
  run(s, "tuned", 0);
}
void BM_ControllerStep_TunedConstrained(benchmark::State& s) {
  run(s, "tuned", 1);
}
void BM_ControllerStep_PaperStableConstrained(benchmark::State& s) {
  run(s, "paper-stable", 1);
}

}  // namespace

BENCHMARK(BM_ControllerStep_TunedHoverNoise)->UseManualTime()->Iterations(200000);
BENCHMARK(BM_ControllerStep_TunedConstrained)->UseManualTime()->Iterations(200000);
BENCHMARK(BM_ControllerStep_PaperStableConstrained)->UseManualTime()->Iterations(200000);

BENCHMARK_MAIN();
