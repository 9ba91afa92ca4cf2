// Reliability outcomes (docs/reliability.md): with the five services in realtime on loopback, run
// as the shipped deployments run them (SCHED_FIFO 50, the loop on core 1), a service is stalled,
// killed or restarted mid-flight, or foreign samples arrive, and the test checks the outcome the
// design promises. Every test flies tests/reliability/hover_move.yaml (hover to 6 s, one move
// 6-10 s, hold to 13 s) on its own domain (116-126).
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "../services/system.hpp"
#include "amsys/model/kinematics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/runtime/planner_node.hpp"
#include "amsys/sim/metrics.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/system.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

const char* kScenario = "tests/reliability/hover_move.yaml";
constexpr double kMoveStart = 6.0, kMoveEnd = 10.0;  // plant time [s]
constexpr double kSettle = 1.0;  // after the move, before the goal is judged [s]
constexpr double kCentimetre = 0.01;

double now_s() {
  return static_cast<double>(util::monotonic_ns()) * 1e-9;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "reliability_" + name;
  test::run("rm -rf " + dir + " && mkdir -p " + dir);
  return dir;
}

// The end-effector reference while it stands still: the hover before the move, the goal after.
struct Reference {
  Eigen::Vector3d hover, goal;
  Reference() {
    const model::VehicleParams v =
        model::load_vehicle_params(std::string(AMSYS_SOURCE_DIR) + "/deploy/config/vehicle.yaml");
    planning::Vec6 zeta;
    zeta << 0, 0, 1, 0, 0, 0;
    hover = model::end_effector_pose(v, runtime::q_of_zeta(zeta)).position;
    goal << 0.32372018749440606, 0.27331908231143121, 0.93622627464298169;
  }
};

struct Change {
  double wall_s;
  std::int64_t stamp_ns;
  int state;
};

// What an operator watching the domain sees, kept for the checks after the run.
class Flight {
 public:
  explicit Flight(Participant& p) {
    truth_ = p.reader<msg::Truth>(TopicId::truth, {.on_data = [this](const msg::Truth& t) {
                                    std::lock_guard lock(m);
                                    on_truth(t);
                                  }});
    state_ = p.reader<msg::PlantFaultState>(
        TopicId::plant_fault_state, {.on_data = [this](const msg::PlantFaultState& s) {
          std::lock_guard lock(m);
          plant_state = s;
          if (failsafe.empty() || failsafe.back().state != s.failsafe) {
            failsafe.push_back({now_s(), s.stamp_ns, s.failsafe});
          }
        }});
    command_ = p.reader<msg::ActuatorCommand>(
        TopicId::actuator_command, {.on_data = [this](const msg::ActuatorCommand& c) {
          std::lock_guard lock(m);
          if (c.stamp_ns > ignore_commands_after_ns) return;  // the test's own
          ++commands;
          last_command_wall_s = now_s();
          // A new controller counts from 0 again; this reader may match it only after its first
          // few commands, so the restart is where seq goes back, not where it is 0.
          if (commands > 1 && c.seq < last_command_seq) restarted_first.push_back(c);
          last_command_seq = c.seq;
          const sim::Vec6 lo = sim::table1_u_min(), hi = sim::table1_u_max();
          for (int j = 0; j < 6; ++j) {
            const double v = c.u[static_cast<std::size_t>(j)];
            if (!(v >= lo[j] && v <= hi[j])) {
              ++outside_limits;
              break;
            }
          }
        }});
    health_ = p.reader<msg::Health>(TopicId::health, {.on_data = [this](const msg::Health& h) {
                                      std::lock_guard lock(m);
                                      if (h.service_id >= 5) return;
                                      last_health[h.service_id] = {now_s(), h.stamp_ns, h.state};
                                      refused[h.service_id] = h.refused_samples;
                                      auto& v = health[h.service_id];
                                      if (v.empty() || v.back().state != h.state) {
                                        v.push_back({now_s(), h.stamp_ns, h.state});
                                      }
                                    }});
  }

  double plant_s() {
    std::lock_guard lock(m);
    return static_cast<double>(plant_ns) * 1e-9;
  }
  bool wait_plant(double t_s, double timeout_s) {
    const double end = now_s() + timeout_s;
    while (plant_s() < t_s) {
      if (now_s() > end) return false;
      std::this_thread::sleep_for(2ms);
    }
    return true;
  }
  // The failsafe states the plant reported from plant time `from_s` on, in order.
  std::vector<int> failsafe_after(double from_s) {
    std::lock_guard lock(m);
    std::vector<int> out;
    for (const Change& c : failsafe) {
      if (static_cast<double>(c.stamp_ns) * 1e-9 >= from_s) out.push_back(c.state);
    }
    return out;
  }
  // The health states the supervisor reported for `service` after wall time `from_wall_s`.
  std::vector<Change> health_after(int service, double from_wall_s) {
    std::lock_guard lock(m);
    std::vector<Change> out;
    for (const Change& c : health[static_cast<std::size_t>(service)]) {
      if (c.wall_s >= from_wall_s) out.push_back(c);
    }
    return out;
  }

  struct Recovery {
    double peak_m = 0;         // worst end-effector error in the window
    double last_above_s = -1;  // plant time of the last error above 1 cm; < 0: never above
    std::size_t samples = 0;
  };
  // The end-effector error against the standing reference between plant times t0 and t1.
  Recovery recovery(double t0, double t1) {
    std::lock_guard lock(m);
    Recovery r;
    for (const auto& [t, e] : ee_error) {
      if (t < t0 || t >= t1) continue;
      ++r.samples;
      r.peak_m = std::max(r.peak_m, e);
      if (e > kCentimetre) r.last_above_s = t;
    }
    return r;
  }
  std::array<double, 6> applied_at(std::uint64_t seq) {
    std::lock_guard lock(m);
    const auto it = applied.find(seq);
    return it == applied.end() ? std::array<double, 6>{} : it->second;
  }

  std::mutex m;
  std::int64_t plant_ns = 0;
  msg::PlantFaultState plant_state{};
  std::vector<Change> failsafe;
  std::array<std::vector<Change>, 5> health;
  std::array<Change, 5> last_health{};     // the newest sample per service
  std::array<std::uint32_t, 5> refused{};  // Health.refused_samples, the newest per service
  std::uint64_t commands = 0, outside_limits = 0;
  double last_command_wall_s = -1;
  std::vector<msg::ActuatorCommand> restarted_first;  // first command seen of each new controller
  std::uint64_t last_command_seq = 0;
  std::int64_t ignore_commands_after_ns = std::numeric_limits<std::int64_t>::max();
  std::map<std::uint64_t, std::array<double, 6>> applied;  // truth seq -> u applied
  double max_tilt = 0;
  std::vector<std::pair<double, double>> ee_error;  // (plant time, error) while the ref stands

 private:
  void on_truth(const msg::Truth& t) {
    plant_ns = std::max(plant_ns, t.stamp_ns);
    const double ts = static_cast<double>(t.stamp_ns) * 1e-9;
    max_tilt = std::max({max_tilt, std::abs(t.q[4]), std::abs(t.q[5])});
    applied[t.seq] = t.u_applied;
    if (ts >= kMoveStart && ts < kMoveEnd + kSettle) return;  // the reference moves
    const Eigen::Vector3d ee(t.ee_position[0], t.ee_position[1], t.ee_position[2]);
    ee_error.emplace_back(ts, (ee - (ts < kMoveStart ? ref_.hover : ref_.goal)).norm());
  }

  Reference ref_;
  std::unique_ptr<Reader<msg::Truth>> truth_;
  std::unique_ptr<Reader<msg::PlantFaultState>> state_;
  std::unique_ptr<Reader<msg::ActuatorCommand>> command_;
  std::unique_ptr<Reader<msg::Health>> health_;
};

std::unique_ptr<Participant> observer(int domain, Vendor v = Vendor::cyclonedds) {
  ParticipantConfig c;
  c.vendor = v;
  c.domain = domain;
  return Participant::create(c);
}

std::string states(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += std::to_string(x) + " ";
  return s;
}

// The failsafe went to the safe descent (after the hold, if that was seen) and back to normal.
bool descended_and_came_back(const std::vector<int>& seen) {
  const auto descent = std::find(seen.begin(), seen.end(), 2);
  if (descent == seen.end()) return false;
  if (descent != seen.begin() && *(descent - 1) != 1) return false;
  return std::find(descent, seen.end(), 0) != seen.end();
}

// The supervisor reported the service lost (2) and, last, ok again (0).
// Lost (2), and ok (0) at some time after it. Not "ok as the last state": under load the
// supervisor can report a few missed deadlines (degraded) at any time afterwards, which says
// nothing of the return.
std::string health_states(const std::vector<Change>& h) {
  std::string out;
  for (const Change& c : h) out += std::to_string(c.state) + " ";
  return out;
}

bool reported_lost_then_ok(const std::vector<Change>& h) {
  const auto lost = std::find_if(h.begin(), h.end(), [](const Change& c) { return c.state == 2; });
  return lost != h.end() &&
         std::any_of(lost, h.end(), [](const Change& c) { return c.state == 0; });
}

// The run to its end: the supervisor exits at the scenario's end, then everything stops.
void finish(test::System& system) {
  EXPECT_EQ(system.child("supervisor").wait(), 0) << system.log_tails();
  system.stop_all();
}

// --- a loop service stopped for 200 ms
// ------------------------------------------------------------

class LoopServiceStopped : public ::testing::TestWithParam<const char*> {};

// SIGSTOP for 200 ms, then SIGCONT, in the hover: the plant holds the last command, then flies
// the safe descent, then blends back to the controller's commands; no command leaves the limits;
// the end-effector is back within 1 cm of its reference well before the move starts.
TEST_P(LoopServiceStopped, For200msHoldThenSafeDescentThenResumeBackWithinACentimetre) {
  const std::string service = GetParam();
  const int domain = service == std::string("estimator") ? 116 : 117;
  auto obs = observer(domain);
  Flight f(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("stop_" + service));
  ASSERT_TRUE(f.wait_plant(2.5, 20)) << "the loop did not start\n" << system.log_tails();
  const double stopped_at = f.plant_s();
  const double stopped_wall = now_s();
  ::kill(system.child(service).pid(), SIGSTOP);
  std::this_thread::sleep_for(200ms);
  ::kill(system.child(service).pid(), SIGCONT);
  ASSERT_TRUE(f.wait_plant(kMoveStart, 20));
  const std::vector<int> seen = f.failsafe_after(stopped_at);
  const Flight::Recovery r = f.recovery(stopped_at, kMoveStart);
  const auto lost = f.health_after(service == std::string("estimator") ? 1 : 3, stopped_wall);
  finish(system);
  std::printf(
      "%s stopped 200 ms at t=%.3f s: failsafe states %s; peak end-effector error %.1f mm, last "
      "above 1 cm at t=%.3f s (%.3f s after the stop); commands outside the limits %llu\n",
      service.c_str(), stopped_at, states(seen).c_str(), 1e3 * r.peak_m, r.last_above_s,
      r.last_above_s - stopped_at, static_cast<unsigned long long>(f.outside_limits));
  // Hold (1), safe descent (2), and back (0): the blend from the failsafe's command. The fault
  // state is reliable but keep-last 1, so the 20 ms of hold may be overwritten by the descent
  // before it is sent; the plant's log says the descent came after 23 ms without a command.
  EXPECT_TRUE(descended_and_came_back(seen)) << states(seen) << system.log_tails();
  EXPECT_TRUE(system.log_has("plant", "failsafe safe descent"));
  EXPECT_TRUE(system.log_has("plant", "leaving the safe descent"));
  EXPECT_EQ(f.outside_limits, 0u);
  EXPECT_LT(f.max_tilt, 0.2);
  EXPECT_GT(r.samples, 2000u);
  // Back within 1 cm: the last excursion above it ends within 2 s of the stop, and from then on
  // to the move (more than a second) the error stays below.
  EXPECT_LT(r.last_above_s, stopped_at + 2.0) << "peak " << r.peak_m;
  EXPECT_LT(r.peak_m, 0.1);
  // The supervisor saw the silence (100 ms without a sample: lost) and the return.
  EXPECT_TRUE(reported_lost_then_ok(lost))
      << "the supervisor on the stopped " << service << ": " << health_states(lost);
}

INSTANTIATE_TEST_SUITE_P(Reliability, LoopServiceStopped,
                         ::testing::Values("estimator", "controller"),
                         [](const auto& info) { return std::string(info.param); });

// --- the controller killed and restarted --------------------------------------------------------

// SIGKILL in the hover, a new controller 1 s later: it starts from the plant's state, the plant
// leaves the safe descent by the resume blend, the supervisor reports the controller lost, then
// ok. The stated bound: the new controller's first command differs from what the safe descent
// applies by the correction it asks for (the vehicle has sunk about 0.3 m in that second), but
// the input the rotors get changes by no more per period across the return than it does from the
// controller's own noise in the hover before the kill, plus 0.5 N.
TEST(Reliability, ControllerKilledAndRestartedOneSecondLaterStartsBumpless) {
  const int domain = 118;
  auto obs = observer(domain);
  Flight f(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("restart_controller"));
  ASSERT_TRUE(f.wait_plant(2.0, 20)) << "the loop did not start\n" << system.log_tails();
  const double killed_at = f.plant_s();
  const double killed_wall = now_s();
  system.child("controller").signal(SIGKILL);
  system.child("controller").wait();
  std::this_thread::sleep_for(1s);
  system.start("controller", "fastdds", true);
  ASSERT_TRUE(f.wait_plant(kMoveStart, 20));
  const std::vector<int> seen = f.failsafe_after(killed_at);
  const Flight::Recovery r = f.recovery(killed_at, kMoveStart);
  const auto health = f.health_after(3, killed_wall);
  msg::ActuatorCommand first{};
  {
    std::lock_guard lock(f.m);
    ASSERT_FALSE(f.restarted_first.empty()) << "no command from a new controller";
    first = f.restarted_first.back();
  }
  const std::array<double, 6> applied = f.applied_at(first.measurement_seq);
  double rotor_jump = 0, joint_jump = 0;
  for (std::size_t j = 0; j < 4; ++j)
    rotor_jump = std::max(rotor_jump, std::abs(first.u[j] - applied[j]));
  for (std::size_t j = 4; j < 6; ++j)
    joint_jump = std::max(joint_jump, std::abs(first.u[j] - applied[j]));
  // The largest change of a rotor's applied input from one period to the next: in the second
  // of hover before the kill, and over the return (the new controller's first 300 periods).
  const auto largest_step = [&](std::uint64_t from, std::uint64_t to) {
    std::lock_guard lock(f.m);
    double m = 0;
    for (std::uint64_t k = from; k < to; ++k) {
      const auto a = f.applied.find(k), b = f.applied.find(k + 1);
      if (a == f.applied.end() || b == f.applied.end()) continue;
      for (std::size_t j = 0; j < 4; ++j) m = std::max(m, std::abs(b->second[j] - a->second[j]));
    }
    return m;
  };
  const auto kill_seq = static_cast<std::uint64_t>(killed_at * 1000);
  const double hover_step = largest_step(kill_seq - 1000, kill_seq);
  const double return_step = largest_step(first.measurement_seq - 5, first.measurement_seq + 300);
  finish(system);
  std::printf(
      "controller killed at t=%.3f s, restarted 1 s later: failsafe states %s; first command of "
      "the new one at t=%.3f s, off what the plant applied by at most %.3f N (rotors) and %.3f N m "
      "(joints); a rotor's applied input changed per period by at most %.3f N over the return, "
      "%.3f N in the hover before; peak end-effector error %.1f mm, last above 1 cm at t=%.3f s\n",
      killed_at, states(seen).c_str(), static_cast<double>(first.stamp_ns) * 1e-9, rotor_jump,
      joint_jump, return_step, hover_step, 1e3 * r.peak_m, r.last_above_s);
  EXPECT_TRUE(descended_and_came_back(seen)) << states(seen);
  EXPECT_TRUE(system.log_has("plant", "leaving the safe descent"));
  // Bumpless: the new controller starts at rest where the vehicle is (control::start_state), and
  // the plant blends from the safe descent's command to its commands over 50 ms.
  EXPECT_GT(hover_step, 0.0);
  EXPECT_LE(return_step, hover_step + 0.5);
  EXPECT_LT(joint_jump, 0.2);
  EXPECT_EQ(f.outside_limits, 0u);
  EXPECT_LT(f.max_tilt, 0.2);
  EXPECT_LT(r.last_above_s, killed_at + 4.0) << "peak " << r.peak_m;
  // The supervisor: lost, then ok again.
  EXPECT_TRUE(reported_lost_then_ok(health)) << health_states(health);
  const auto lost =
      std::find_if(health.begin(), health.end(), [](const Change& c) { return c.state == 2; });
  if (lost != health.end()) {
    EXPECT_LT(lost->wall_s - killed_wall, 0.5) << "the loss was reported late";
  }
}

// --- the planner killed mid-move ----------------------------------------------------------------

// The controller has the whole plan (transient-local, all segments of it): killed at 7.5 s, in
// the middle of the 6-10 s move, the planner is not needed to finish it and hold the goal. A
// restarted planner gets the supervisor's goals again and makes no new plan the controller would
// take (the same plans, the same ids), so nothing is flown again.
TEST(Reliability, PlannerKilledMidMoveTheControllerFinishesTheMoveAndHolds) {
  const int domain = 119;
  auto obs = observer(domain);
  Flight f(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("kill_planner"));
  ASSERT_TRUE(f.wait_plant(7.5, 30)) << system.log_tails();
  system.child("planner").signal(SIGKILL);
  system.child("planner").wait();
  const double held_from = kMoveEnd + kSettle, restart_at = held_from + 0.8;
  ASSERT_TRUE(f.wait_plant(restart_at, 20));
  const Flight::Recovery held = f.recovery(held_from, restart_at);
  system.start("planner", "fastdds", true);
  ASSERT_TRUE(f.wait_plant(12.9, 20));
  const Flight::Recovery after = f.recovery(restart_at, 12.9);
  std::vector<int> seen = f.failsafe_after(7.5);
  finish(system);
  std::printf(
      "planner killed at t=7.5 s: end-effector error at the goal %.1f mm (t %.1f-%.1f s) and "
      "after the planner's restart %.1f mm (t %.1f-12.9 s)\n",
      1e3 * held.peak_m, held_from, restart_at, 1e3 * after.peak_m, restart_at);
  EXPECT_GT(held.samples, 500u);
  EXPECT_FALSE(system.log_has("controller", "plan 3 in use")) << "a new plan was taken";
  EXPECT_LT(held.peak_m, kCentimetre) << "the move was not finished";
  EXPECT_LT(after.peak_m, kCentimetre) << "something was flown after the planner's restart";
  for (int s : seen) EXPECT_LT(s, 2) << "safe descent: " << states(seen);
  EXPECT_EQ(f.outside_limits, 0u);
}

// --- the supervisor killed
// ------------------------------------------------------------------------

// The supervisor is not in the loop: killed, the plant and controller go on (no safe descent,
// commands keep coming); restarted, it reports every service ok, and a replayed goal is not
// planned again.
TEST(Reliability, SupervisorKilledTheLoopFliesOnARestartedOneReportsEveryServiceOk) {
  const int domain = 120;
  auto obs = observer(domain);
  Flight f(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("kill_supervisor"));
  ASSERT_TRUE(f.wait_plant(2.0, 20)) << system.log_tails();
  system.child("supervisor").signal(SIGKILL);
  system.child("supervisor").wait();
  const double killed_wall = now_s();
  std::uint64_t before = 0;
  {
    std::lock_guard lock(f.m);
    before = f.commands;
  }
  std::this_thread::sleep_for(1s);
  std::uint64_t during = 0;
  {
    std::lock_guard lock(f.m);
    during = f.commands - before;
  }
  system.start("supervisor", "fastdds", true);
  const double restarted_wall = now_s();
  bool all_ok = false;
  const double end = now_s() + 5;
  while (!all_ok && now_s() < end) {
    std::this_thread::sleep_for(50ms);
    all_ok = true;
    std::lock_guard lock(f.m);
    for (const Change& h : f.last_health)
      all_ok = all_ok && h.wall_s > restarted_wall && h.state == 0;
  }
  const double reported_after = now_s() - restarted_wall;
  const Flight::Recovery r = f.recovery(2.0, kMoveStart);
  const std::vector<int> seen = f.failsafe_after(0.0);
  finish(system);
  std::printf(
      "supervisor killed: %llu commands in the next second; the restarted one reported every "
      "service ok within %.2f s; peak end-effector error in the hover %.1f mm\n",
      static_cast<unsigned long long>(during), reported_after, 1e3 * r.peak_m);
  EXPECT_GT(during, 800u) << "the loop did not fly on without the supervisor";
  std::string last;
  {
    std::lock_guard lock(f.m);
    for (const Change& h : f.last_health) last += std::to_string(h.state) + " ";
  }
  EXPECT_TRUE(all_ok) << "the restarted supervisor did not report every service ok: " << last;
  for (int s : seen) EXPECT_LT(s, 2) << "safe descent: " << states(seen);
  EXPECT_LT(r.peak_m, kCentimetre);
  EXPECT_TRUE(system.log_has("planner", "received again")) << "the replayed goal was planned";
  (void)killed_wall;
}

// --- duplicated, reordered and stale commands ----------------------------------------------------

// A foreign writer sends copies of the controller's commands (duplicates) and answers to older
// measurements (stale, reordered), with a distinctive value: refused, counted in the plant's
// fault state, never applied; the loop flies on.
TEST(Reliability, DuplicatedReorderedAndStaleCommandsAreRefusedCountedNeverApplied) {
  const int domain = 121;
  auto obs = observer(domain);
  Flight f(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("stale_commands"));
  ASSERT_TRUE(f.wait_plant(2.0, 20)) << system.log_tails();
  auto bad = obs->writer<msg::ActuatorCommand>(TopicId::actuator_command);
  ASSERT_TRUE(bad->wait_for_match(5s));
  constexpr double kMark = 0.123;  // a rotor force no hover command has
  std::uint64_t sent = 0;
  for (int i = 0; i < 200; ++i) {
    std::uint64_t k = 0;
    {
      std::lock_guard lock(f.m);
      k = static_cast<std::uint64_t>(f.plant_ns / 1'000'000);
    }
    msg::ActuatorCommand c{};
    c.seq = 0;  // as a restarted controller's: the seq does not decide
    c.u = {kMark, kMark, kMark, kMark, 0, 0};
    c.measurement_seq = k - 50;  // 50 periods old
    c.stamp_ns = static_cast<std::int64_t>(k - 50) * 1'000'000;
    bad->write(c);
    ++sent;
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(f.wait_plant(kMoveStart, 20));
  msg::PlantFaultState state{};
  std::uint64_t marked = 0;
  {
    std::lock_guard lock(f.m);
    state = f.plant_state;
    for (const auto& [seq, u] : f.applied) marked += u[0] == kMark;
  }
  const std::vector<int> seen = f.failsafe_after(2.0);
  finish(system);
  std::printf("sent %llu stale commands: the plant counted %u stale or duplicated, applied %llu\n",
              static_cast<unsigned long long>(sent), state.stale_commands,
              static_cast<unsigned long long>(marked));
  EXPECT_GT(state.stale_commands, sent / 2) << "best effort: most arrive";
  EXPECT_EQ(marked, 0u) << "a stale command was applied";
  EXPECT_TRUE(system.log_has("plant", "refused stale command"));
  for (int s : seen) EXPECT_LT(s, 2) << "safe descent: " << states(seen);
}

// --- bad content on every input topic
// -------------------------------------------------------------

// A foreign participant (Fast DDS; the observer is Cyclone DDS) publishes well-formed samples with
// bad content on every input topic: each is refused by the service that reads it, which names it
// in its log, and the loop flies on as before.
TEST(Reliability, BadContentOnEveryInputTopicIsRefusedAndTheLoopFliesOn) {
  const int domain = 124;
  auto obs = observer(domain);
  Flight f(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("bad_content"));
  ASSERT_TRUE(f.wait_plant(2.0, 20)) << system.log_tails();
  auto foreign = observer(domain, Vendor::fastdds);
  auto meas = foreign->writer<msg::Measurement>(TopicId::measurement);
  auto est = foreign->writer<msg::StateEstimate>(TopicId::state_estimate);
  auto cmd = foreign->writer<msg::ActuatorCommand>(TopicId::actuator_command);
  auto traj = foreign->writer<msg::TrajectorySegment>(TopicId::trajectory);
  auto goal = foreign->writer<msg::TaskGoal>(TopicId::task_goal);
  auto fault = foreign->writer<msg::FaultCommand>(TopicId::fault_command);
  auto payload = foreign->writer<msg::PayloadEvent>(TopicId::payload_event);
  ASSERT_TRUE(meas->wait_for_match(5s) && est->wait_for_match(5s) && cmd->wait_for_match(5s) &&
              traj->wait_for_match(5s) && goal->wait_for_match(5s) && fault->wait_for_match(5s) &&
              payload->wait_for_match(5s));
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  msg::TrajectorySegment seg{};
  seg.plan_id = 1000;
  seg.segment_count = 0;  // a plan of no segment
  traj->write(seg);
  seg.plan_id = 1001;
  seg.segment_count = 1;
  seg.duration_ns = 1'000'000'000;
  seg.p0[2] = kNaN;
  traj->write(seg);
  msg::TaskGoal g{};
  g.goal_id = 77;
  g.start_ns = 3'000'000'000;
  g.duration_ns = 1'000'000'000;
  g.position = {kNaN, 0, 1};
  g.rotation = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  goal->write(g);
  msg::FaultCommand fc{};
  fc.command_id = 4242;
  fc.actuator = 9;  // no such actuator
  fc.loss = 0.3;
  fault->write(fc);
  msg::PayloadEvent pe{};
  pe.command_id = 4343;
  pe.mass_kg = 5.0;  // beyond the 1 kg the arm carries
  payload->write(pe);
  for (int i = 0; i < 20; ++i) {  // best effort: a few of each
    std::uint64_t k = 0;
    {
      std::lock_guard lock(f.m);
      k = static_cast<std::uint64_t>(f.plant_ns / 1'000'000);
    }
    msg::Measurement m{};
    m.seq = k + 1;
    m.stamp_ns = static_cast<std::int64_t>(k + 1) * 1'000'000;
    m.q = {0, 0, 1, 0, 0, 0, 0, kNaN};
    meas->write(m);
    msg::StateEstimate e{};
    e.measurement_seq = k;
    e.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
    e.q = {0, 0, 1, 0, 0, 0, 0, 0};
    e.qd = {0, 0, kInf, 0, 0, 0, 0, 0};
    est->write(e);
    msg::ActuatorCommand c{};
    c.measurement_seq = k;
    c.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
    c.u = {3, 3, 3, 30, 0, 0};  // 30 N: beyond the 8 N a rotor gives
    cmd->write(c);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(f.wait_plant(kMoveStart, 20));
  const Flight::Recovery r = f.recovery(2.0, kMoveStart);
  const std::vector<int> seen = f.failsafe_after(2.0);
  msg::PlantFaultState state{};
  std::array<std::uint32_t, 5> refused{};
  {
    std::lock_guard lock(f.m);
    state = f.plant_state;
    refused = f.refused;
  }
  finish(system);
  std::printf(
      "bad content: plant refused %u commands; peak end-effector error %.1f mm; Health's refused "
      "samples: plant %u, estimator %u, planner %u, controller %u\n",
      state.refused_commands, 1e3 * r.peak_m, refused[0], refused[1], refused[2], refused[3]);
  EXPECT_TRUE(system.log_has("estimator", "refused measurement")) << system.log_tails();
  EXPECT_TRUE(system.log_has("controller", "refused state estimate"));
  EXPECT_TRUE(system.log_has("controller", "refused plan 1000"));
  EXPECT_TRUE(system.log_has("controller", "refused plan 1001"));
  EXPECT_TRUE(system.log_has("planner", "goal 77 refused"));
  EXPECT_TRUE(system.log_has("plant", "refused fault command 4242"));
  EXPECT_TRUE(system.log_has("plant", "refused payload event 4343"));
  EXPECT_TRUE(system.log_has("plant", "refused command"));
  EXPECT_GT(state.refused_commands, 0u);
  // Counted in Health, per service: the plant its commands and the fault and payload command,
  // the estimator its measurements, the planner goal 77, the controller its estimates and plans
  // 1000 and 1001.
  EXPECT_GE(refused[0], 3u) << system.log_tails();
  EXPECT_GE(refused[1], 1u);
  EXPECT_EQ(refused[2], 1u);
  EXPECT_GE(refused[3], 3u);
  EXPECT_TRUE(system.log_has("supervisor", "planner: refused 1 input sample(s)"));
  for (int s : seen) EXPECT_LT(s, 2) << "safe descent: " << states(seen);
  EXPECT_LT(r.peak_m, kCentimetre);
  std::uint64_t applied_bad = 0;
  {
    std::lock_guard lock(f.m);
    // Taken, it would be applied clipped to the rotor's 8 N.
    for (const auto& [seq, u] : f.applied) applied_bad += u[0] == 3.0 && u[3] == 8.0;
  }
  EXPECT_EQ(applied_bad, 0u) << "the 30 N command was applied";
}

// --- malformed datagrams on the wire
// ----------------------------------------------------------------

// tools/campaign/rtps_fuzz.py sends 3000 datagrams in 3 s to the domain's RTPS ports on loopback:
// mutations of the services' own traffic (captured first) and random ones. What must hold: no
// service crashes (each one stops cleanly, exit 0, when the run is over), and the vehicle stays
// safe: no command outside the limits is applied, and if the commands stop the plant's failsafe
// flies. And the loop itself flies on: a mutated datagram can carry a genuine writer's id with a
// sequence number far ahead, after which that writer's real samples would look old to their
// readers (plain RTPS has no message authentication; DDS Security adds it), and the services of
// both vendors refuse such datagrams before their vendor parses them (docs/reliability.md).
void fuzz_the_flying_loop(int domain, const std::string& vendor) {
  auto obs = observer(domain);
  Flight f(*obs);
  const test::Vendors all{vendor, vendor, vendor, vendor, vendor, {}};
  test::System system(domain, "realtime", test::scenario_path(kScenario), all,
                      fresh_dir("fuzz_" + vendor));
  ASSERT_TRUE(f.wait_plant(1.5, 20)) << system.log_tails();
  const double t0 = f.plant_s();
  const double wall0 = now_s();
  // The observer is the test's instrument, not a service under test: a mutated truth sample sent
  // to it would be taken for the plant's. Its own unicast ports are spared (the two well-known
  // multicast ones, which the services have bound too, are not).
  std::string spared;
  for (int port : test::udp_ports_of(getpid())) {
    if (port == 7400 + 250 * domain || port == 7401 + 250 * domain) continue;
    spared += (spared.empty() ? "" : ",") + std::to_string(port);
  }
  const auto fuzz = test::run("python3 " + std::string(AMSYS_SOURCE_DIR) +
                              "/tools/campaign/rtps_fuzz.py --domain " + std::to_string(domain) +
                              " --count 3000 --seconds 3 --capture 0.5 --spare-ports " + spared);
  // To the scenario's end by the wall clock (the observer may be cut off too), then stop.
  const double end_wall = wall0 + (13.0 - t0) + 1.0;
  while (now_s() < end_wall) std::this_thread::sleep_for(50ms);
  system.stop_all();
  std::printf("%s", fuzz.out.c_str());
  const bool descended = system.log_has("plant", "failsafe safe descent");
  std::printf("the loop %s\n",
              descended ? "was cut: the plant flew the safe descent" : "flew on through the burst");
  EXPECT_FALSE(descended) << "the burst cut the loop\n" << system.log_tails();
  ASSERT_EQ(fuzz.exit_code, 0) << fuzz.out;
  EXPECT_NE(fuzz.out.find("sent 3000 datagrams"), std::string::npos) << fuzz.out;
  for (const char* name : {"plant", "estimator", "planner", "controller", "supervisor"}) {
    EXPECT_EQ(system.child(name).wait(), 0) << name << " did not exit cleanly\n"
                                            << system.log_tails();
  }
  EXPECT_TRUE(system.log_has("plant", "stopped at t=")) << "the plant did not run to its end";
  // Never applied: anything outside the vehicle's physical limits (the plant refuses it), nor
  // outside the controller's limits (Table 1: rotors 6 N), which only forged commands could carry.
  const model::VehicleParams vehicle =
      model::load_vehicle_params(test::scenario_path("deploy/config/vehicle.yaml"));
  std::uint64_t applied_outside = 0, above_table1 = 0;
  double max_rotor = 0.0;
  {
    std::lock_guard lock(f.m);
    const sim::Vec6 hi1 = sim::table1_u_max(), lo1 = sim::table1_u_min();
    for (const auto& [seq, u] : f.applied) {
      for (int j = 0; j < 6; ++j) {
        const double v = u[static_cast<std::size_t>(j)];
        applied_outside += !(v >= vehicle.u_min[j] && v <= vehicle.u_max[j]);
        above_table1 += !(v >= lo1[j] && v <= hi1[j]);
        if (j < 4) max_rotor = std::max(max_rotor, v);
      }
    }
  }
  std::printf("applied: largest rotor input %.3f N; %llu values outside Table 1's limits\n",
              max_rotor, static_cast<unsigned long long>(above_table1));
  EXPECT_EQ(applied_outside, 0u) << "applied outside the vehicle's physical limits";
  EXPECT_EQ(above_table1, 0u) << "applied outside the controller's limits";
}

TEST(Reliability, MalformedRtpsDatagramsOnEveryPortCrashNoCycloneDdsServiceNorApplyBadCommands) {
  fuzz_the_flying_loop(126, "cyclonedds");
}

// With the Fast DDS 2.9 of Debian, a datagram whose statistics submessage (0x80, which eProsima
// participants append to their messages) is not the last or has another length aborts the
// receiving process (an assert in the library). The services' Fast DDS participants drop such
// datagrams before Fast DDS parses them, and those whose sequence numbers jump far ahead of their
// writer's (amsys/transport/rtps_guard.hpp), as the Cyclone DDS services do.
TEST(Reliability, MalformedRtpsDatagramsOnEveryPortCrashNoFastDdsServiceNorApplyBadCommands) {
  fuzz_the_flying_loop(127, "fastdds");
}

// --- the recorder killed -------------------------------------------------------------------------

std::vector<std::string> lines_of(const std::string& path, bool& last_complete) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  last_complete = text.empty() || text.back() == '\n';
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) out.push_back(line);
  if (!last_complete && !out.empty()) out.pop_back();  // the row cut by the kill
  return out;
}

class RecorderKilled : public ::testing::TestWithParam<Vendor> {};

// SIGKILL gives the recorder no time to flush: the CSV holds whole rows only, each with all its
// columns, the samples in order without a gap, and every sample received more than about a second
// before the kill (the recorder writes its files out every second).
TEST_P(RecorderKilled, BySigkillItsCsvIsValidUpToTheLastCompleteRow) {
  const Vendor recorder_vendor = GetParam();
  const int domain = recorder_vendor == Vendor::fastdds ? 122 : 123;
  const std::string dir = fresh_dir("sigkill_" + std::string(vendor_name(recorder_vendor)));
  test::Child recorder(
      {test::bin("amsys-record"), "--out", dir, "--mode", "lockstep", "--topics", "measurement",
       "--no-sim-layout", "--dds", std::string(vendor_name(recorder_vendor)), "--domain",
       std::to_string(domain)},
      dir + ".log");
  ParticipantConfig config;
  config.vendor = recorder_vendor == Vendor::fastdds ? Vendor::cyclonedds : Vendor::fastdds;
  config.domain = domain;
  config.mode = LoopMode::lockstep;
  auto participant = Participant::create(config);
  auto writer = participant->writer<msg::Measurement>(TopicId::measurement);
  ASSERT_TRUE(writer->wait_for_match(15s));
  ASSERT_TRUE(test::wait_for_line(dir + ".log", "writer(s) matched", 15));
  // About 2 kHz for 1.5 s, then SIGKILL while the stream goes on.
  msg::Measurement m{};
  std::vector<double> sent_at;
  double killed_at = 0;
  for (std::uint64_t k = 0; k < 4000; ++k) {
    m.seq = k;
    m.q[0] = static_cast<double>(k);
    writer->write(m);
    sent_at.push_back(now_s());
    if (k == 3000) {
      recorder.signal(SIGKILL);
      killed_at = now_s();
    }
    std::this_thread::sleep_for(500us);
  }
  recorder.wait();
  bool last_complete = false;
  const std::vector<std::string> lines = lines_of(dir + "/amsys_measurement.csv", last_complete);
  std::printf("killed with %zu complete rows in the CSV, the last row %s\n",
              lines.empty() ? 0 : lines.size() - 1, last_complete ? "complete" : "cut (dropped)");
  ASSERT_FALSE(lines.empty()) << "not even the header";
  // The recorder writes its CSVs out every second: at most the last second (and a little, for
  // the machine's delays) is lost.
  const auto older = static_cast<std::size_t>(
      std::count_if(sent_at.begin(), sent_at.end(), [&](double t) { return t < killed_at - 1.5; }));
  EXPECT_GE(lines.size() - 1, older) << "rows lost from more than 1.5 s before the kill";
  const auto columns = [](const std::string& l) {
    return static_cast<std::size_t>(std::count(l.begin(), l.end(), ',')) + 1;
  };
  const std::size_t width = columns(lines[0]);
  // The Measurement's columns as the recorder writes them, send_ns (the loop latency's stamp) last.
  EXPECT_EQ(width, 12u) << lines[0];
  for (std::size_t i = 1; i < lines.size(); ++i) {
    ASSERT_EQ(columns(lines[i]), width) << "row " << i << ": " << lines[i];
    ASSERT_EQ(std::strtod(lines[i].c_str(), nullptr), static_cast<double>(i - 1))
        << "gap or repeat at row " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Reliability, RecorderKilled,
                         ::testing::Values(Vendor::fastdds, Vendor::cyclonedds),
                         [](const auto& info) { return std::string(vendor_name(info.param)); });

}  // namespace
