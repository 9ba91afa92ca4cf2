// runtime::FaultDiagnoser in the in-process closed loop (issue 5 item 3): the scenario runner
// (plant with the paper's noise, tuned controller, planner) stepped one period at a time, the
// diagnoser fed what the supervisor gets over DDS: plant time, the controller's q_hat and
// tau_dis_hat, the command, and the payload the plant reports. Goal: within 2 s of a single-rotor
// loss of 20 % or more the right rotor, the loss within +-10 points; no false alarm fault-free.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "amsys/planning/scenario.hpp"
#include "amsys/runtime/diagnosis.hpp"
#include "amsys/sim/runner.hpp"
#include "core_loop.hpp"

using namespace amsys;

namespace {

planning::Scenario base_scenario(const std::string& file, double duration_s) {
  planning::Scenario sc = planning::load_scenario(test::kRoot + "/deploy/scenarios/" + file);
  sc.duration_s = duration_s;
  return sc;
}

planning::ScenarioEvent fault_event(double t, int actuator, double loss) {
  planning::ScenarioEvent e;
  e.time_s = t;
  e.type = planning::EventType::kFault;
  e.fault.actuator = actuator;
  e.fault.loss = loss;
  e.label = planning::actuator_name(actuator);
  return e;
}

planning::ScenarioEvent payload_event(double t, bool attach, double kg = 0.150) {
  planning::ScenarioEvent e;
  e.time_s = t;
  e.type = attach ? planning::EventType::kPayloadAttach : planning::EventType::kPayloadRelease;
  e.payload_kg = attach ? kg : 0.0;
  e.label = attach ? "attach" : "release";
  return e;
}

// What one run tells about the diagnosis.
struct Trace {
  runtime::DiagnosisResult at_end;
  // Per actuator: first time flagged, the estimate then, and the result at given probe times.
  std::array<double, 6> first_flag_t{-1, -1, -1, -1, -1, -1};
  std::array<double, 6> first_flag_loss{-1, -1, -1, -1, -1, -1};
  // Range of the reported loss while flagged.
  std::array<double, 6> est_min{2, 2, 2, 2, 2, 2};
  std::array<double, 6> est_max{-1, -1, -1, -1, -1, -1};
  double end_t = 0.0;
  // The vehicle (truth): largest tilt and vertical speed, and when it first lost control: tilt
  // beyond 0.25 rad or vertical speed beyond 0.3 m/s (-1: never).
  double max_tilt = 0.0;
  double max_vz = 0.0;
  double tilted_t = -1.0;
  // Range of the reported loss while flagged and the vehicle still controlled (before tilted_t).
  std::array<double, 6> level_min{2, 2, 2, 2, 2, 2};
  std::array<double, 6> level_max{-1, -1, -1, -1, -1, -1};
  std::vector<std::pair<double, runtime::DiagnosisResult>> probes;
  bool diverged = false;
  // Margins of the fault-free runs: the largest candidate loss seen, and the longest time any
  // candidate stayed above the threshold (a verdict needs confirm_s).
  double max_candidate = 0.0;
  int max_candidate_actuator = -1;
  double max_candidate_t = 0.0;
  double longest_above_s = 0.0;
};

Trace run(const planning::Scenario& sc, std::vector<double> probe_times, std::uint64_t seed = 1,
          const runtime::DiagnosisOptions& options = {}) {
  sim::RunOptions o;
  o.seed = seed;
  sim::ScenarioRunner runner(sc, model::default_vehicle_params(), test::tuned_profile(), o);
  runtime::FaultDiagnoser diag(model::default_vehicle_params(), options);
  Trace tr;
  std::size_t next_probe = 0;
  std::array<double, 6> above_since{-1, -1, -1, -1, -1, -1};
  while (!runner.done()) {
    runner.step();
    const sim::StepRecord& r = runner.last_record();
    diag.update(r.t_s, r.q_hat, r.tau_dis_hat, r.u, r.payload_kg > 0.0, r.payload_kg);
    const runtime::DiagnosisResult& d = diag.result();
    const double tilt = std::max(std::abs(r.q[model::kTheta]), std::abs(r.q[model::kPhi]));
    const double vz = std::abs(r.qd[model::kZ]);
    tr.max_tilt = std::max(tr.max_tilt, tilt);
    tr.max_vz = std::max(tr.max_vz, vz);
    if ((tilt > 0.25 || vz > 0.3) && tr.tilted_t < 0) tr.tilted_t = r.t_s;
    for (std::size_t j = 0; j < 6; ++j) {
      if (d.faulty[j] && tr.first_flag_t[j] < 0) {
        tr.first_flag_t[j] = r.t_s;
        tr.first_flag_loss[j] = d.estimated_loss[j];
      }
      if (d.faulty[j]) {
        tr.est_min[j] = std::min(tr.est_min[j], d.estimated_loss[j]);
        tr.est_max[j] = std::max(tr.est_max[j], d.estimated_loss[j]);
        if (tr.tilted_t < 0) {
          tr.level_min[j] = std::min(tr.level_min[j], d.estimated_loss[j]);
          tr.level_max[j] = std::max(tr.level_max[j], d.estimated_loss[j]);
        }
      }
    }
    for (std::size_t j = 0; j < 6; ++j) {
      const double c = d.candidate_loss[j];
      if (c > tr.max_candidate) {
        tr.max_candidate = c;
        tr.max_candidate_actuator = static_cast<int>(j);
        tr.max_candidate_t = r.t_s;
      }
      if (c > options.loss_threshold) {
        if (above_since[j] < 0) above_since[j] = r.t_s;
        tr.longest_above_s = std::max(tr.longest_above_s, r.t_s - above_since[j]);
      } else {
        above_since[j] = -1;
      }
    }
    while (next_probe < probe_times.size() && r.t_s >= probe_times[next_probe] - 1e-9) {
      tr.probes.emplace_back(r.t_s, d);
      ++next_probe;
    }
  }
  tr.diverged = runner.metrics().diverged();
  tr.at_end = diag.result();
  tr.end_t = runner.last_record().t_s;
  return tr;
}

std::string flags(const runtime::DiagnosisResult& d) {
  std::string s;
  for (int j = 0; j < 6; ++j) {
    if (!d.faulty[static_cast<std::size_t>(j)]) continue;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s %.3f (at %.3f s)", s.empty() ? "" : ", ",
                  planning::actuator_name(j).c_str(), d.estimated_loss[static_cast<std::size_t>(j)],
                  d.detected_t[static_cast<std::size_t>(j)]);
    s += buf;
  }
  return s.empty() ? "none" : s;
}

std::string margins(const Trace& tr) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "largest candidate loss %.3f (%s at %.2f s), longest above the threshold %.3f s",
                tr.max_candidate,
                tr.max_candidate_actuator >= 0
                    ? planning::actuator_name(tr.max_candidate_actuator).c_str()
                    : "-",
                tr.max_candidate_t, tr.longest_above_s);
  return buf;
}

}  // namespace

// One rotor loses 20, 30, 40 or 50 % at 3 s in hover: named within 2 s, the reported loss within
// +-10 points from the first report on, nothing else ever flagged. A 50 % loss needs 5.9 N of the
// controller's 6 N limit on that rotor (hover 2.94 N per rotor): the tuned controller cannot hold
// the vehicle, it falls or tilts beyond 0.25 rad within 1-2 s. Then the loss is asserted only while
// the vehicle was still controlled (|tilt| < 0.25 rad, |dz/dt| < 0.3 m/s); nothing else may be
// flagged while it tumbles (the diagnoser holds its verdicts there).
class DiagnosisSingleRotor : public ::testing::TestWithParam<int> {};

TEST_P(DiagnosisSingleRotor, NamesTheRotorAndItsLossWithinTwoSeconds) {
  const int rotor = GetParam();
  const auto j = static_cast<std::size_t>(rotor);
  for (double loss : {0.2, 0.3, 0.4, 0.5}) {
    const double t_fault = 3.0;
    planning::Scenario sc = base_scenario("hover.yaml", t_fault + 2.5);
    sc.goals.clear();
    sc.events = {fault_event(t_fault, rotor, loss)};
    const Trace tr = run(sc, {});
    const runtime::DiagnosisResult& d = tr.at_end;
    std::printf(
        "[ diagnosis ] rotor%d loss %.2f at %.1f s: detected after %.3f s with %.3f; "
        "reported %.3f..%.3f while controlled, %.3f..%.3f until %.2f s; max tilt %.3f rad, "
        "max |dz/dt| %.3f m/s%s; flagged: %s\n",
        rotor + 1, loss, t_fault, tr.first_flag_t[j] - t_fault, tr.first_flag_loss[j],
        tr.level_min[j], tr.level_max[j], tr.est_min[j], tr.est_max[j], tr.end_t, tr.max_tilt,
        tr.max_vz, tr.tilted_t >= 0 ? " (vehicle not held)" : "", flags(d).c_str());
    if (loss <= 0.4) {
      EXPECT_FALSE(tr.diverged) << "rotor" << rotor + 1 << " loss " << loss;
      EXPECT_LT(tr.tilted_t, 0.0) << "rotor" << rotor + 1 << " loss " << loss;
      EXPECT_NEAR(tr.est_min[j], loss, 0.1) << "rotor" << rotor + 1 << " loss " << loss;
      EXPECT_NEAR(tr.est_max[j], loss, 0.1) << "rotor" << rotor + 1 << " loss " << loss;
    }
    ASSERT_GE(tr.first_flag_t[j], t_fault)
        << "rotor" << rotor + 1 << " loss " << loss << " never named: " << flags(d);
    EXPECT_LE(tr.first_flag_t[j] - t_fault, 2.0);
    EXPECT_TRUE(tr.tilted_t < 0 || tr.first_flag_t[j] < tr.tilted_t) << "named before it falls";
    EXPECT_TRUE(d.faulty[j]) << flags(d);
    EXPECT_NEAR(tr.level_min[j], loss, 0.1) << "rotor" << rotor + 1 << " loss " << loss;
    EXPECT_NEAR(tr.level_max[j], loss, 0.1) << "rotor" << rotor + 1 << " loss " << loss;
    for (std::size_t k = 0; k < 6; ++k) {
      if (k != j) {
        EXPECT_LT(tr.first_flag_t[k], 0.0)
            << planning::actuator_name(static_cast<int>(k)) << " also flagged; rotor" << rotor + 1
            << " loss " << loss;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Rotor, DiagnosisSingleRotor, ::testing::Values(0, 1, 2, 3));

// No false alarm without faults, with the paper's noise: a long hover, the paper's move, and the
// paper scenario without its faults (two moves, the payload held 15-55 s with the arm out).
class DiagnosisFaultFree : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(DiagnosisFaultFree, ThirtySecondsOfHoverRaiseNoAlarm) {
  planning::Scenario sc = base_scenario("hover.yaml", 30.0);
  sc.goals.clear();
  const Trace tr = run(sc, {}, GetParam());
  ASSERT_FALSE(tr.diverged);
  std::printf("[ diagnosis ] 30 s hover, seed %llu: flagged %s; %s\n",
              static_cast<unsigned long long>(GetParam()), flags(tr.at_end).c_str(),
              margins(tr).c_str());
  for (bool f : tr.at_end.faulty) EXPECT_FALSE(f) << flags(tr.at_end);
}

TEST_P(DiagnosisFaultFree, ThePaperMoveRaisesNoAlarm) {
  const planning::Scenario sc = base_scenario("hover.yaml", 20.0);  // move 3-9 s, hold
  const Trace tr = run(sc, {}, GetParam());
  ASSERT_FALSE(tr.diverged);
  std::printf("[ diagnosis ] hover.yaml move, seed %llu: flagged %s; %s\n",
              static_cast<unsigned long long>(GetParam()), flags(tr.at_end).c_str(),
              margins(tr).c_str());
  for (bool f : tr.at_end.faulty) EXPECT_FALSE(f) << flags(tr.at_end);
}

INSTANTIATE_TEST_SUITE_P(Seed, DiagnosisFaultFree, ::testing::Values(1u, 2u, 3u));

TEST(DiagnosisFaultFreePaper, MovesAndThePayloadRaiseNoAlarm) {
  planning::Scenario sc = base_scenario("paper.yaml", 70.0);
  std::vector<planning::ScenarioEvent> payload_only;
  for (const planning::ScenarioEvent& e : sc.events) {
    if (e.type == planning::EventType::kPayloadAttach ||
        e.type == planning::EventType::kPayloadRelease) {
      payload_only.push_back(e);
    }
  }
  ASSERT_EQ(payload_only.size(), 2u);
  sc.events = payload_only;
  const Trace tr = run(sc, {});
  ASSERT_FALSE(tr.diverged);
  std::printf("[ diagnosis ] paper.yaml without faults: flagged %s; %s\n", flags(tr.at_end).c_str(),
              margins(tr).c_str());
  for (bool f : tr.at_end.faulty) EXPECT_FALSE(f) << flags(tr.at_end);
}

// A payload picked and released in hover with the arm hanging, through the payload input.
TEST(DiagnosisFaultFreePaper, PayloadInHoverRaisesNoAlarm) {
  planning::Scenario sc = base_scenario("hover.yaml", 20.0);
  sc.goals.clear();
  sc.events = {payload_event(4.0, true), payload_event(12.0, false)};
  const Trace tr = run(sc, {});
  ASSERT_FALSE(tr.diverged);
  std::printf("[ diagnosis ] payload in hover: flagged %s; %s\n", flags(tr.at_end).c_str(),
              margins(tr).c_str());
  for (bool f : tr.at_end.faulty) EXPECT_FALSE(f) << flags(tr.at_end);
}

// The paper scenario as shipped: rotor1 -20 % at 25 s, rotor3 -30 % at 35 s with rotor 1 still
// faulty, joint1 -25 % at 45 s while the arm carries the payload.
TEST(DiagnosisPaperScenario, MultiFaultSequence) {
  const planning::Scenario sc = base_scenario("paper.yaml", 70.0);
  const std::vector<double> probes = {24.9, 25.5, 26.0, 27.0, 34.9, 35.5, 36.0, 37.0,
                                      44.9, 45.5, 46.0, 47.0, 54.9, 56.0, 59.9, 69.9};
  const Trace tr = run(sc, probes);
  ASSERT_FALSE(tr.diverged);
  for (const auto& [t, d] : tr.probes) {
    std::printf("[ diagnosis ] paper t=%5.1f s: %s\n", t, flags(d).c_str());
  }
  auto at = [&](double t) -> const runtime::DiagnosisResult& {
    for (const auto& p : tr.probes) {
      if (std::abs(p.first - t) < 0.01) return p.second;
    }
    throw std::logic_error("no probe");
  };
  // Nothing before the first fault (payload picked at 15 s, move 5-11 s).
  for (bool f : at(24.9).faulty) EXPECT_FALSE(f);
  // Rotor 1 within 2 s, nothing else until rotor 3 fails.
  const runtime::DiagnosisResult& d27 = at(27.0);
  EXPECT_TRUE(d27.faulty[0]) << flags(d27);
  EXPECT_NEAR(d27.estimated_loss[0], 0.2, 0.1);
  for (std::size_t k = 1; k < 6; ++k) EXPECT_FALSE(at(34.9).faulty[k]) << flags(at(34.9));
  // Rotor 3 within 2 s, rotor 1 still named with its loss.
  const runtime::DiagnosisResult& d37 = at(37.0);
  EXPECT_TRUE(d37.faulty[0]) << flags(d37);
  EXPECT_TRUE(d37.faulty[2]) << flags(d37);
  EXPECT_NEAR(d37.estimated_loss[0], 0.2, 0.1);
  EXPECT_NEAR(d37.estimated_loss[2], 0.3, 0.1);
  EXPECT_FALSE(d37.faulty[1]);
  EXPECT_FALSE(d37.faulty[3]);
  // Servo 1 while it carries the arm and payload.
  const runtime::DiagnosisResult& d47 = at(47.0);
  EXPECT_TRUE(d47.faulty[4]) << flags(d47);
  EXPECT_NEAR(d47.estimated_loss[4], 0.25, 0.1);
  EXPECT_FALSE(d47.faulty[5]) << flags(d47);
}

// Ramped, repaired and temporary faults with the payload held (ramped-fault.yaml): rotor 2 to 60 %
// over 10-12 s, repaired at 25 s; servo 2 to 70 % over 15-20 s; both named, then withdrawn.
TEST(DiagnosisRampedFaults, NamesRampedAndTemporaryFaultsAndWithdrawsRepairedOnes) {
  const planning::Scenario sc = base_scenario("ramped-fault.yaml", 30.0);
  const Trace tr = run(sc, {14.0, 19.9, 24.9, 27.0, 29.9});
  ASSERT_FALSE(tr.diverged);
  for (const auto& [t, d] : tr.probes) {
    std::printf("[ diagnosis ] ramped-fault t=%5.1f s: %s\n", t, flags(d).c_str());
  }
  ASSERT_EQ(tr.probes.size(), 5u);
  const runtime::DiagnosisResult& d14 = tr.probes[0].second;
  EXPECT_TRUE(d14.faulty[1]) << flags(d14);
  EXPECT_NEAR(d14.estimated_loss[1], 0.4, 0.1);
  EXPECT_LE(tr.first_flag_t[1], 12.0 + 2.0) << "within 2 s of reaching the full loss";
  const runtime::DiagnosisResult& d20 = tr.probes[1].second;
  EXPECT_TRUE(d20.faulty[1]) << flags(d20);
  EXPECT_TRUE(d20.faulty[5]) << flags(d20);
  EXPECT_NEAR(d20.estimated_loss[5], 0.3, 0.1);
  const runtime::DiagnosisResult& d25 = tr.probes[2].second;
  EXPECT_FALSE(d25.faulty[5]) << "servo 2 back to nominal at 20 s: " << flags(d25);
  EXPECT_TRUE(d25.faulty[1]) << flags(d25);
  const runtime::DiagnosisResult& d27 = tr.probes[3].second;
  EXPECT_FALSE(d27.faulty[1]) << "rotor 2 repaired at 25 s: " << flags(d27);
  for (std::size_t k : {0u, 2u, 3u, 4u}) {
    EXPECT_LT(tr.first_flag_t[k], 0.0) << planning::actuator_name(static_cast<int>(k));
  }
  for (bool f : tr.probes[4].second.faulty) EXPECT_FALSE(f);
}
