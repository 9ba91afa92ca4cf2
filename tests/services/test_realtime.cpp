// The five services in realtime mode on loopback (domains 210-215): the loop holds, the plant's
// failsafe, refused commands, live fault injection and diagnosis.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "amsys/sim/metrics.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/system.hpp"
#include "system.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

const char* kScenario = "tests/services/realtime_hover.yaml";

std::unique_ptr<Participant> observer(int domain, Vendor v = Vendor::cyclonedds) {
  ParticipantConfig c;
  c.vendor = v;
  c.domain = domain;
  return Participant::create(c);
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name;
  test::run("rm -rf " + dir + " && mkdir -p " + dir);
  return dir;
}

double now_s() {
  return static_cast<double>(util::monotonic_ns()) * 1e-9;
}

// What an operator watching the domain sees.
struct Watch {
  std::mutex m;
  msg::PlantFaultState state{};
  bool have_state = false;
  std::uint8_t max_failsafe = 0;
  std::uint8_t max_failsafe_since_mark = 0;  // worst failsafe state since mark()
  bool armed = false;                        // failsafe timing recorded only after arm()
  double failsafe_seen_s = -1;               // wall time the first failsafe state arrived
  std::int64_t failsafe_stamp_ns = -1;
  msg::ActuatorCommand last_cmd{};
  // The test's own stray commands (stamped far ahead) are not the controller's.
  std::int64_t ignore_commands_after_ns = std::numeric_limits<std::int64_t>::max();
  double last_cmd_s = -1;
  std::uint64_t commands = 0;
  std::uint64_t commands_outside_limits = 0;
  std::array<msg::Health, 5> health{};
  double controller_lost_s = -1;
  msg::FaultDiagnosis diagnosis{};
  double max_tilt = 0;
  double min_z = 10, max_z = -10;
  std::uint64_t truth = 0;

  std::unique_ptr<Reader<msg::PlantFaultState>> r1;
  std::unique_ptr<Reader<msg::ActuatorCommand>> r2;
  std::unique_ptr<Reader<msg::Health>> r3;
  std::unique_ptr<Reader<msg::FaultDiagnosis>> r4;
  std::unique_ptr<Reader<msg::Truth>> r5;

  explicit Watch(Participant& p) {
    r1 = p.reader<msg::PlantFaultState>(
        TopicId::plant_fault_state, {.on_data = [this](const msg::PlantFaultState& s) {
          std::lock_guard lock(m);
          state = s;
          have_state = true;
          max_failsafe = std::max(max_failsafe, s.failsafe);
          max_failsafe_since_mark = std::max(max_failsafe_since_mark, s.failsafe);
          if (armed && s.failsafe != 0 && failsafe_seen_s < 0) {
            failsafe_seen_s = now_s();
            failsafe_stamp_ns = s.stamp_ns;
          }
        }});
    r2 = p.reader<msg::ActuatorCommand>(TopicId::actuator_command,
                                        {.on_data = [this](const msg::ActuatorCommand& c) {
                                          std::lock_guard lock(m);
                                          if (c.stamp_ns > ignore_commands_after_ns) return;
                                          last_cmd = c;
                                          last_cmd_s = now_s();
                                          ++commands;
                                          const sim::Vec6 lo = sim::table1_u_min();
                                          const sim::Vec6 hi = sim::table1_u_max();
                                          for (int j = 0; j < 6; ++j) {
                                            const double v = c.u[static_cast<std::size_t>(j)];
                                            if (!(v >= lo[j] && v <= hi[j])) {
                                              ++commands_outside_limits;
                                              break;
                                            }
                                          }
                                        }});
    r3 = p.reader<msg::Health>(
        TopicId::health, {.on_data = [this](const msg::Health& h) {
          std::lock_guard lock(m);
          if (h.service_id < 5) health[h.service_id] = h;
          if (armed && h.service_id == 3 && h.state == 2 && controller_lost_s < 0) {
            controller_lost_s = now_s();
          }
        }});
    r4 = p.reader<msg::FaultDiagnosis>(TopicId::fault_diagnosis,
                                       {.on_data = [this](const msg::FaultDiagnosis& d) {
                                         std::lock_guard lock(m);
                                         diagnosis = d;
                                       }});
    r5 = p.reader<msg::Truth>(TopicId::truth, {.on_data = [this](const msg::Truth& t) {
                                std::lock_guard lock(m);
                                ++truth;
                                max_tilt = std::max({max_tilt, std::abs(t.q[4]), std::abs(t.q[5])});
                                min_z = std::min(min_z, t.q[2]);
                                max_z = std::max(max_z, t.q[2]);
                              }});
  }
  // Start watching for the failsafe (and a lost controller) from now on.
  void arm() {
    std::lock_guard lock(m);
    armed = true;
    failsafe_seen_s = -1;
    failsafe_stamp_ns = -1;
    controller_lost_s = -1;
  }
  // Start a new worst-failsafe record (max_failsafe_since_mark) from now on.
  void mark() {
    std::lock_guard lock(m);
    max_failsafe_since_mark = state.failsafe;
  }
  template <class F>
  bool wait_for(F&& done, double timeout_s) {
    const double end = now_s() + timeout_s;
    while (now_s() < end) {
      {
        std::lock_guard lock(m);
        if (done()) return true;
      }
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }
};

TEST(Realtime, LoopHoldsThroughHoverAndAGoalWithoutFailsafe) {
  const int domain = 210;
  auto obs = observer(domain);
  Watch w(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("rt_hover"));
  EXPECT_EQ(system.child("supervisor").wait(), 0);
  std::this_thread::sleep_for(300ms);
  system.stop_all();
  std::lock_guard lock(w.m);
  ASSERT_TRUE(w.have_state);
  std::printf("scheduling of the loop's services: %s\n",
              system.log_has("plant", "SCHED_FIFO priority")
                  ? "SCHED_FIFO"
                  : "normal (SCHED_FIFO not permitted on this machine)");
  const double periods = 15000.0;
  std::printf(
      "commands %llu, plant missed command deadlines %u (%.3f %% of periods), supervisor "
      "counts missed deadlines: plant %u estimator %u controller %u; max tilt %.3f rad, "
      "z in [%.3f, %.3f] m\n",
      static_cast<unsigned long long>(w.commands), w.state.missed_deadlines,
      100.0 * w.state.missed_deadlines / periods, w.health[0].missed_deadlines,
      w.health[1].missed_deadlines, w.health[3].missed_deadlines, w.max_tilt, w.min_z, w.max_z);
  // This VM wakes threads up milliseconds late now and then (docs/architecture.md, "Missed
  // deadlines and the hold"): single missed command deadlines happen and are bridged by the
  // hold of the last valid command (failsafe = 1, counted in missed_deadlines). The failsafe's
  // safe behaviour (failsafe = 2) must never begin.
  EXPECT_LT(w.max_failsafe, 2) << "the plant left the hold for the safe descent\n"
                               << system.log_tails();
  EXPECT_LT(w.state.missed_deadlines / periods, 0.005);
  // The supervisor's counts are its view from outside the loop: a sample late at the supervisor
  // counts, though the loop had it in time. On the 2-core Intel Xeon VM they reached 0.53-0.57 %
  // in one whole-suite run of five (the plant's own count 0.02 %), hence 1 % here.
  for (int service : {0, 1, 3}) {  // measurement, state estimate, actuator command
    EXPECT_LT(w.health[service].missed_deadlines / periods, 0.01) << "service " << service;
  }
  EXPECT_EQ(w.state.refused_commands, 0u);
  EXPECT_EQ(w.commands_outside_limits, 0u);
  EXPECT_GT(w.commands, 0.9 * periods);
  EXPECT_LT(w.max_tilt, 0.2);
  EXPECT_GT(w.min_z, 0.9);
  EXPECT_LT(w.max_z, 1.3);
}

TEST(Realtime, KilledControllerPutsThePlantInFailsafeAndARestartedOneResumes) {
  const int domain = 211;
  auto obs = observer(domain);
  Watch w(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {}, fresh_dir("rt_kill"));
  ASSERT_TRUE(w.wait_for([&] { return w.commands > 3000; }, 20)) << "loop did not start";
  // A stray writer keeps sending valid commands stamped ahead of plant time (a controller
  // still answering a previous plant run): they answer no measurement of this plant and must not
  // keep the failsafe away.
  auto stray = obs->writer<msg::ActuatorCommand>(TopicId::actuator_command);
  ASSERT_TRUE(stray->wait_for_match(5s));
  msg::ActuatorCommand future{};
  {
    std::lock_guard lock(w.m);
    future = w.last_cmd;
  }
  future.stamp_ns += 1'000'000'000'000LL;  // 1000 s ahead
  {
    std::lock_guard lock(w.m);
    w.ignore_commands_after_ns = future.stamp_ns - 1;
  }
  w.arm();
  system.child("controller").signal(SIGKILL);
  const double killed = now_s();
  bool failsafe = false;
  for (int i = 0; i < 2000 && !failsafe; ++i) {  // 2 s at most; not under w.m (own delivery)
    stray->write(future);
    std::this_thread::sleep_for(1ms);
    std::lock_guard lock(w.m);
    failsafe = w.failsafe_seen_s > 0;
  }
  ASSERT_TRUE(failsafe) << "no failsafe: commands stamped ahead of plant time kept it away";
  ASSERT_TRUE(w.wait_for([&] { return w.controller_lost_s > 0; }, 2)) << "supervisor silent";
  {
    std::lock_guard lock(w.m);
    const double periods = (w.failsafe_stamp_ns - w.last_cmd.stamp_ns) / 1e6;
    std::printf(
        "failsafe at plant time %.1f control periods after the last command; supervisor "
        "reported the controller lost %.3f s after SIGKILL\n",
        periods, w.controller_lost_s - killed);
    EXPECT_LE(periods, 5.0);
    EXPECT_LT(w.controller_lost_s - killed, 0.5);
    w.commands_outside_limits = 0;
  }
  std::this_thread::sleep_for(500ms);  // into the safe descent
  system.start("controller", "fastdds", true);
  const std::uint64_t before = w.commands;
  ASSERT_TRUE(w.wait_for([&] { return w.commands > before + 1000 && w.state.failsafe == 0; }, 10))
      << "the restarted controller did not take over";
  // From here on the loop runs as before the kill: a single late command may still be bridged
  // by the hold (failsafe 1, see the test above), but the safe descent must not come back.
  w.mark();
  std::this_thread::sleep_for(1s);
  system.stop_all();
  std::lock_guard lock(w.m);
  EXPECT_EQ(w.commands_outside_limits, 0u) << "a command left the actuator limits";
  EXPECT_LT(w.max_failsafe_since_mark, 2) << "the safe descent began again after the restart\n"
                                          << system.log_tails();
  EXPECT_LT(w.max_tilt, 0.3);
}

TEST(Realtime, BadCommandsAreRefusedAndALiveRotorFaultIsDiagnosed) {
  const int domain = 212;
  auto obs = observer(domain);
  Watch w(*obs);
  test::System system(domain, "realtime", test::scenario_path(kScenario), {},
                      fresh_dir("rt_fault"));
  ASSERT_TRUE(w.wait_for([&] { return w.commands > 2000; }, 20)) << "loop did not start";
  w.mark();
  // A NaN command and an out-of-limit one: refused and counted, the loop goes on.
  auto bad = obs->writer<msg::ActuatorCommand>(TopicId::actuator_command);
  ASSERT_TRUE(bad->wait_for_match(5s));
  msg::ActuatorCommand c{};
  c.u = {3, 3, 3, 3, 0, 0};
  c.u[1] = std::nan("");
  msg::ActuatorCommand too_big{};
  too_big.u = {50, 3, 3, 3, 0, 0};
  // Best-effort like every command: send each a few times so at least one of each arrives.
  for (int i = 0; i < 5; ++i) {
    bad->write(c);
    bad->write(too_big);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(w.wait_for([&] { return w.state.refused_commands >= 2; }, 3))
      << "the plant did not count the refused commands";
  const std::uint64_t before = w.commands;
  ASSERT_TRUE(w.wait_for([&] { return w.commands > before + 500; }, 5)) << "the loop stopped";
  // Rotor 2 loses 30 % while the system runs.
  const auto fault = test::run(test::bin("amsys-fault") + " --dds cyclonedds --domain " +
                               std::to_string(domain) + " inject --actuator rotor2 --loss 0.3");
  const double injected = now_s();
  EXPECT_EQ(fault.exit_code, 0) << fault.out;
  EXPECT_NE(fault.out.find("0.70"), std::string::npos) << fault.out;
  const bool named = w.wait_for([&] { return w.diagnosis.faulty[1]; }, 2.0);
  const double named_after = now_s() - injected;
  system.stop_all();
  std::lock_guard lock(w.m);
  std::printf("diagnosis: rotor2 %s after %.2f s, estimated loss %.3f; others flagged: %d %d %d\n",
              named ? "named" : "NOT named", named_after, w.diagnosis.estimated_loss[1],
              w.diagnosis.faulty[0], w.diagnosis.faulty[2], w.diagnosis.faulty[3]);
  EXPECT_TRUE(named) << "the supervisor did not name rotor 2 within 2 s";
  EXPECT_NEAR(w.diagnosis.estimated_loss[1], 0.3, 0.1);
  EXPECT_FALSE(w.diagnosis.faulty[0] || w.diagnosis.faulty[2] || w.diagnosis.faulty[3]);
  // The refused commands changed nothing: the loop runs on and the safe descent never begins.
  // (A preemption stall of the machine can still trip the deadline for a moment and start the
  // hold, failsafe 1; that is reported, not hidden.)
  std::printf("worst failsafe state seen during the run: %d\n", w.max_failsafe_since_mark);
  EXPECT_LT(w.max_failsafe_since_mark, 2) << system.log_tails();
}

}  // namespace
