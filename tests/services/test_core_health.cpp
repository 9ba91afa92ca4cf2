// runtime::HealthTracker (issue 5 item 3): the supervisor's judgement of each service from
// samples, deadline and liveliness events and the staleness of what it sees; and how
// runtime::SupervisorNode names services silent together. Times are the supervisor's monotonic
// clock in seconds.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "amsys/model/params.hpp"
#include "amsys/runtime/health.hpp"
#include "amsys/runtime/supervisor_node.hpp"

using namespace amsys;
using namespace amsys::runtime;

namespace {

HealthOptions options() {
  HealthOptions o;
  o.stale_s = 0.2;
  o.degraded_window_s = 1.0;
  o.degraded_misses = 5;
  return o;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The loop as the supervisor hears it, a period every millisecond from t until `until`:
// measurement, estimate and command, and with `authority` the controller's status saying it.
void hear_loop(SupervisorNode& node, double& t, double until,
               std::optional<double> authority = std::nullopt) {
  for (; t < until; t += 1e-3) {
    msg::Measurement m{};
    m.stamp_ns = static_cast<std::int64_t>(t * 1e9);
    node.on_measurement(m, t, t);
    node.on_estimate(msg::StateEstimate{}, t, t);
    node.on_command(msg::ActuatorCommand{}, t, t);
    if (authority) {
      msg::ControllerStatus st{};
      st.heading_authority = *authority;
      node.on_status(st);
    }
  }
}

std::string joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const auto& line : lines) all += line + "\n";
  return all;
}

}  // namespace

TEST(HealthTracker, NamesEveryService) {
  EXPECT_EQ(service_name(msg::ServiceId::plant), "plant");
  EXPECT_EQ(service_name(msg::ServiceId::estimator), "estimator");
  EXPECT_EQ(service_name(msg::ServiceId::planner), "planner");
  EXPECT_EQ(service_name(msg::ServiceId::controller), "controller");
  EXPECT_EQ(service_name(msg::ServiceId::supervisor), "supervisor");
}

TEST(HealthTracker, UnseenServicesAreLostAndSilenceBeforeTheFirstSampleIsNoMiss) {
  HealthTracker h(options());
  for (int s = 0; s < kServiceCount; ++s) {
    const ServiceHealth& e = h.evaluate(static_cast<msg::ServiceId>(s), 10.0);
    EXPECT_EQ(e.level, msg::HealthState::lost);
    EXPECT_EQ(e.last_error, "not seen yet");
  }
  for (int k = 0; k < 10; ++k) h.on_deadline_missed(msg::ServiceId::controller, 10.0 + 0.01 * k);
  h.on_sample(msg::ServiceId::controller, 10.2);
  const ServiceHealth& c = h.evaluate(msg::ServiceId::controller, 10.2);
  EXPECT_EQ(c.level, msg::HealthState::ok);
  EXPECT_EQ(c.missed_deadlines, 0u);
}

// A periodic service (plant, estimator, controller) silent longer than stale_s is lost, and ok
// again with its next sample.
TEST(HealthTracker, PeriodicServiceSilentBeyondStaleIsLostUntilItsNextSample) {
  const HealthOptions o = options();
  HealthTracker h(o);
  double t = 100.0;
  for (int k = 0; k < 500; ++k, t += 0.001) h.on_sample(msg::ServiceId::controller, t);
  EXPECT_EQ(h.evaluate(msg::ServiceId::controller, t).level, msg::HealthState::ok);
  EXPECT_EQ(h.evaluate(msg::ServiceId::controller, t - 0.001 + o.stale_s * 0.99).level,
            msg::HealthState::ok);
  const ServiceHealth& lost = h.evaluate(msg::ServiceId::controller, t - 0.001 + o.stale_s * 1.01);
  EXPECT_EQ(lost.level, msg::HealthState::lost);
  EXPECT_TRUE(contains(lost.last_error, "no sample for")) << lost.last_error;
  h.on_sample(msg::ServiceId::controller, t + 1.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::controller, t + 1.0).level, msg::HealthState::ok);
  // Other services are unaffected.
  EXPECT_EQ(h.evaluate(msg::ServiceId::plant, t).level, msg::HealthState::lost);
}

// The shipped default: the controller killed while samples flowed is lost within the issue's
// 0.5 s.
TEST(HealthTracker, DefaultStalenessReportsAKilledControllerWithinHalfASecond) {
  const HealthOptions o{};
  EXPECT_GT(o.stale_s, 0.0);
  EXPECT_LT(o.stale_s, 0.5);
  HealthTracker h(o);
  h.on_sample(msg::ServiceId::controller, 5.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::controller, 5.0 + o.stale_s * 0.5).level,
            msg::HealthState::ok);
  EXPECT_EQ(h.evaluate(msg::ServiceId::controller, 5.5).level, msg::HealthState::lost);
}

// Planner and supervisor publish on events, not periodically: alive by liveliness alone.
TEST(HealthTracker, EventDrivenServicesStayOkWhileAliveWithoutSamples) {
  HealthTracker h(options());
  h.on_liveliness(msg::ServiceId::planner, 1, 1.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::planner, 1.0).level, msg::HealthState::ok);
  EXPECT_EQ(h.evaluate(msg::ServiceId::planner, 60.0).level, msg::HealthState::ok);
  h.mark_ok(msg::ServiceId::supervisor, 2.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::supervisor, 2.0).level, msg::HealthState::ok);
}

TEST(HealthTracker, LivelinessLostIsLostAndCountedOncePerLoss) {
  HealthTracker h(options());
  h.on_sample(msg::ServiceId::estimator, 1.0);
  h.on_liveliness(msg::ServiceId::estimator, 1, 1.0);
  h.on_liveliness(msg::ServiceId::estimator, 0, 1.05);
  h.on_liveliness(msg::ServiceId::estimator, 0, 1.06);  // a second event for the same loss
  const ServiceHealth& e = h.evaluate(msg::ServiceId::estimator, 1.07);
  EXPECT_EQ(e.level, msg::HealthState::lost);
  EXPECT_EQ(e.last_error, "liveliness lost");
  EXPECT_EQ(e.liveliness_lost, 1u);
  // Restarted: alive again and sampling.
  h.on_liveliness(msg::ServiceId::estimator, 1, 3.0);
  h.on_sample(msg::ServiceId::estimator, 3.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::estimator, 3.0).level, msg::HealthState::ok);
  h.on_liveliness(msg::ServiceId::estimator, 0, 4.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::estimator, 4.0).liveliness_lost, 2u);
  // A restarted periodic service that is alive but not sampling yet is still lost (stale).
  h.on_liveliness(msg::ServiceId::estimator, 1, 6.0);
  EXPECT_EQ(h.evaluate(msg::ServiceId::estimator, 6.0).level, msg::HealthState::lost);
}

// degraded_misses deadline misses within degraded_window_s: degraded; older ones age out; all are
// counted.
TEST(HealthTracker, DeadlineMissesInTheWindowDegradeThenAgeOut) {
  const HealthOptions o = options();
  HealthTracker h(o);
  double t = 50.0;
  h.on_sample(msg::ServiceId::plant, t);
  for (int k = 0; k < o.degraded_misses - 1; ++k) {
    h.on_deadline_missed(msg::ServiceId::plant, t + 0.1 * k);
  }
  t += 0.5;
  h.on_sample(msg::ServiceId::plant, t);
  EXPECT_EQ(h.evaluate(msg::ServiceId::plant, t).level, msg::HealthState::ok);
  h.on_deadline_missed(msg::ServiceId::plant, t);
  const ServiceHealth& d = h.evaluate(msg::ServiceId::plant, t);
  EXPECT_EQ(d.level, msg::HealthState::degraded);
  EXPECT_EQ(d.missed_deadlines, static_cast<std::uint32_t>(o.degraded_misses));
  EXPECT_TRUE(contains(d.last_error, std::to_string(o.degraded_misses) + " missed deadlines"))
      << d.last_error;
  // The first misses leave the window; the service keeps sampling.
  t += o.degraded_window_s * 0.7;
  h.on_sample(msg::ServiceId::plant, t);
  EXPECT_EQ(h.evaluate(msg::ServiceId::plant, t).level, msg::HealthState::ok);
  EXPECT_EQ(h.evaluate(msg::ServiceId::plant, t).missed_deadlines,
            static_cast<std::uint32_t>(o.degraded_misses));
}

// More misses than the tracker keeps times for: still degraded, all counted.
TEST(HealthTracker, AStormOfMissesStaysDegradedAndCounted) {
  HealthTracker h(options());
  h.on_sample(msg::ServiceId::controller, 1.0);
  double t = 1.0;
  for (int k = 0; k < 1000; ++k) {
    t += 0.0005;
    h.on_deadline_missed(msg::ServiceId::controller, t);
    h.on_sample(msg::ServiceId::controller, t);
  }
  const ServiceHealth& d = h.evaluate(msg::ServiceId::controller, t);
  EXPECT_EQ(d.level, msg::HealthState::degraded);
  EXPECT_EQ(d.missed_deadlines, 1000u);
}

// The supervisor itself stalled: the deadline fired, but the samples it then takes show that
// the writer wrote on time. Those events are taken back; a real gap of the writer stays counted.
TEST(HealthTracker, MissesTheWriterDidNotCauseAreTakenBackByTheSourceTimestamps) {
  HealthOptions o = options();
  o.deadline_s = 3e-3;
  HealthTracker h(o);
  double t = 10.0, src = 1000.0;
  h.on_sample(msg::ServiceId::estimator, t, src);
  // 10 ms in which this process took nothing: three deadline events.
  for (int k = 1; k <= 3; ++k) h.on_deadline_missed(msg::ServiceId::estimator, t + 3e-3 * k);
  EXPECT_EQ(h.evaluate(msg::ServiceId::estimator, t + 0.01).missed_deadlines, 3u);
  // Then the queued samples arrive, written 1 ms apart by the estimator.
  for (int k = 1; k <= 10; ++k) h.on_sample(msg::ServiceId::estimator, t + 0.0101, src + 1e-3 * k);
  t += 0.0101;
  src += 0.01;
  EXPECT_EQ(h.evaluate(msg::ServiceId::estimator, t).missed_deadlines, 0u);
  EXPECT_EQ(h.withdrawn_misses(msg::ServiceId::estimator), 3u);
  // Five events and then a sample the writer wrote 16 ms after its previous one: they stand,
  // and the service is degraded.
  for (int k = 1; k <= 5; ++k) h.on_deadline_missed(msg::ServiceId::estimator, t + 3e-3 * k);
  h.on_sample(msg::ServiceId::estimator, t + 0.016, src + 0.016);
  const ServiceHealth& d = h.evaluate(msg::ServiceId::estimator, t + 0.016);
  EXPECT_EQ(d.missed_deadlines, 5u);
  EXPECT_EQ(d.level, msg::HealthState::degraded);
  EXPECT_EQ(h.withdrawn_misses(msg::ServiceId::estimator), 3u);
}

// Withdrawn events leave the degraded window as well: five stalls of this process, each
// taken back, never make the writer look degraded.
TEST(HealthTracker, WithdrawnMissesDoNotDegrade) {
  HealthTracker h(options());
  double t = 1.0, src = 500.0;
  h.on_sample(msg::ServiceId::plant, t, src);
  for (int k = 0; k < 6; ++k) {
    t += 0.01;
    h.on_deadline_missed(msg::ServiceId::plant, t);
    src += 1e-3;
    h.on_sample(msg::ServiceId::plant, t, src);
  }
  const ServiceHealth& d = h.evaluate(msg::ServiceId::plant, t);
  EXPECT_EQ(d.level, msg::HealthState::ok) << d.last_error;
  EXPECT_EQ(d.missed_deadlines, 0u);
  EXPECT_EQ(h.withdrawn_misses(msg::ServiceId::plant), 6u);
}

// runtime::SupervisorNode with the hosts known (--service-hosts): the plant and the estimator
// of another host falling silent together are that host silent, by name; the controller of the
// supervisor's own host, silent because its input is, waits for it; once the plant is heard
// again its failsafe state is said.
TEST(SupervisorSilence, NamesASilentHostAndTheServiceWaitingForItThenThePlantsFailsafe) {
  HealthOptions o = options();
  SupervisorNode node(model::default_vehicle_params(), o, 0);
  node.set_hosts({"vehicle", "vehicle", "ground", "ground", "ground"});
  double t = 1.0;
  const auto loop = [&](double until) { hear_loop(node, t, until); };
  node.on_segment(msg::TrajectorySegment{}, t);
  loop(2.0);
  EXPECT_TRUE(node.tick(t).warnings.empty());
  // The link goes: nothing arrives for 0.5 s; the plant holds, then descends meanwhile.
  t += 0.5;
  const SupervisorNode::Report& cut = node.tick(t);
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_TRUE(contains(cut.warnings[0], "host vehicle silent (plant, estimator)"))
      << cut.warnings[0];
  EXPECT_TRUE(contains(cut.warnings[0], "controller silent, waiting for estimator"))
      << cut.warnings[0];
  EXPECT_TRUE(contains(cut.health[0].last_error.data(), "host vehicle silent"))
      << cut.health[0].last_error.data();
  EXPECT_TRUE(contains(cut.health[3].last_error.data(), "waits for estimator"))
      << cut.health[3].last_error.data();
  EXPECT_TRUE(node.tick(t + 0.1).warnings.empty()) << "said once per change";
  // Back: the samples flow again and the plant's fault state arrives.
  t += 0.1;
  loop(t + 0.05);
  msg::PlantFaultState s{};
  s.failsafe = static_cast<std::uint8_t>(msg::FailsafeState::safe_descent);
  s.stamp_ns = 2'020'000'000;
  s.missed_deadlines = 42;
  node.on_plant_state(s);
  const SupervisorNode::Report& back = node.tick(t);
  const std::string info = joined(back.info);
  EXPECT_TRUE(contains(info, "plant heard again after 0.6")) << info;
  EXPECT_TRUE(contains(info,
                       "failsafe safe descent at plant time 2.020 s, 42 missed command "
                       "deadlines (42 during the silence)"))
      << info;
  EXPECT_TRUE(contains(info, "every service heard again")) << info;
}

// Without the hosts the supervisor cannot tell a cut link from dead services: it says who is
// silent, and which one waits for its input.
// What each service says it refused reaches its Health sample, and the log (at most once a
// second per service, with the increase since it last said it); a
// lower count is taken for a foreign or reordered sample, except the first after a loss of
// liveliness: a restarted service counting from 0 again, added to what it refused before.
TEST(SupervisorRefusals, EachServicesCountIsInItsHealthAndSaidOncePerIncrease) {
  SupervisorNode node(model::default_vehicle_params(), options(), 0);
  const double t = 1.0;
  msg::StateEstimate e{};
  e.refused_inputs = 2;
  node.on_estimate(e, t, t);
  msg::ActuatorCommand c{};
  c.refused_inputs = 3;
  node.on_command(c, t, t);
  msg::PlantFaultState s{};
  s.refused_commands = 1;
  s.stale_commands = 4;
  s.refused_events = 2;
  node.on_plant_state(s);
  msg::TrajectorySegment seg{};
  seg.refused_goals = 1;
  node.on_segment(seg, t);
  const SupervisorNode::Report& r = node.tick(t);
  auto refused = [&](msg::ServiceId id) {
    return r.health[static_cast<std::size_t>(id)].refused_samples;
  };
  EXPECT_EQ(refused(msg::ServiceId::plant), 7u);
  EXPECT_EQ(refused(msg::ServiceId::estimator), 2u);
  EXPECT_EQ(refused(msg::ServiceId::planner), 1u);
  EXPECT_EQ(refused(msg::ServiceId::controller), 3u);
  EXPECT_EQ(refused(msg::ServiceId::supervisor), 0u);
  int told = 0;
  for (const std::string& w : r.warnings) told += contains(w, "input sample(s)") ? 1 : 0;
  EXPECT_EQ(told, 4);
  bool estimator_told = false;
  for (const std::string& w : r.warnings) {
    estimator_told |= w == "estimator: refused 2 input sample(s) since the last report (2 in all)";
  }
  EXPECT_TRUE(estimator_told);
  // Nothing new: nothing said, the counts stay.
  const SupervisorNode::Report& r2 = node.tick(t + 0.1);
  for (const std::string& w : r2.warnings) EXPECT_FALSE(contains(w, "input sample(s)")) << w;
  EXPECT_EQ(r2.health[1].refused_samples, 2u);
  // A lower count (a foreign writer's, say) hides nothing.
  e.refused_inputs = 0;
  node.on_estimate(e, t + 0.12, t + 0.12);
  EXPECT_EQ(node.tick(t + 0.13).health[1].refused_samples, 2u);
  // The estimator restarted and refused one sample since: in Health at once, said a second after
  // the last time.
  node.on_liveliness(msg::ServiceId::estimator, 0, t + 0.14);
  e.refused_inputs = 1;
  node.on_estimate(e, t + 0.15, t + 0.15);
  const SupervisorNode::Report& early = node.tick(t + 0.2);
  EXPECT_EQ(early.health[1].refused_samples, 3u);
  for (const std::string& w : early.warnings) EXPECT_FALSE(contains(w, "input sample(s)")) << w;
  const SupervisorNode::Report& r3 = node.tick(t + 1.0);
  EXPECT_EQ(r3.health[1].refused_samples, 3u);
  bool said = false;
  for (const std::string& w : r3.warnings) {
    said |= w == "estimator: refused 1 input sample(s) since the last report (3 in all)";
  }
  EXPECT_TRUE(said);
}

TEST(SupervisorSilence, WithoutHostsNamesTheSilentServices) {
  SupervisorNode node(model::default_vehicle_params(), options(), 0);
  double t = 1.0;
  for (; t < 1.5; t += 1e-3) {
    node.on_measurement(msg::Measurement{}, t, t);
    node.on_command(msg::ActuatorCommand{}, t, t);
  }
  node.tick(t);
  t += 0.5;
  const SupervisorNode::Report& r = node.tick(t);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], "silent: plant, controller");
}

// docs/control.md §9.5: while the controller's status says it has given up heading (rotors
// saturated past the feasibility boundary), its Health is degraded and says why, and the log says
// the change once; back to ok when the authority is full again.
TEST(SupervisorHeading, ControllerThatGaveUpHeadingIsDegradedWhileItLasts) {
  SupervisorNode node(model::default_vehicle_params(), options(), 0);
  double t = 1.0;
  const auto loop = [&](double until, double authority) { hear_loop(node, t, until, authority); };
  const auto controller = [](const SupervisorNode::Report& r) -> const msg::Health& {
    return r.health[static_cast<std::size_t>(msg::ServiceId::controller)];
  };
  node.on_segment(msg::TrajectorySegment{}, t);
  loop(1.5, 1.0);
  const SupervisorNode::Report& full = node.tick(t);
  EXPECT_EQ(controller(full).state, static_cast<std::uint8_t>(msg::HealthState::ok));
  EXPECT_STREQ(controller(full).last_error.data(), "");

  loop(2.0, 0.0);
  const SupervisorNode::Report& given_up = node.tick(t);
  EXPECT_EQ(controller(given_up).state, static_cast<std::uint8_t>(msg::HealthState::degraded));
  EXPECT_TRUE(
      contains(controller(given_up).last_error.data(), "heading given up: rotors saturated"))
      << controller(given_up).last_error.data();
  const std::string info = joined(given_up.info);
  EXPECT_TRUE(contains(info, "controller: degraded - heading given up")) << info;
  // The other services are not affected.
  EXPECT_EQ(given_up.health[static_cast<std::size_t>(msg::ServiceId::plant)].state,
            static_cast<std::uint8_t>(msg::HealthState::ok));

  loop(2.1, 0.4);  // coming back: still degraded until the authority is full
  EXPECT_EQ(controller(node.tick(t)).state, static_cast<std::uint8_t>(msg::HealthState::degraded));
  loop(2.2, 1.0);
  const SupervisorNode::Report& back = node.tick(t);
  EXPECT_EQ(controller(back).state, static_cast<std::uint8_t>(msg::HealthState::ok));
  EXPECT_STREQ(controller(back).last_error.data(), "");
}
