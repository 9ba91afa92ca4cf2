// amsys-record: per-topic columns from the field lists; the amsys-sim layout assembled from topics
// that arrive interleaved; amsys-report on the result; and SIGTERM in lockstep mode with a
// publisher in this process: every sample received before the signal is in the CSV.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "../transport/process.hpp"
#include "amsys/record/sim_layout.hpp"
#include "amsys/record/topic_csv.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/time.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// Domains 224-227 belong to these tests (transport tests use 100-199, test_fault_cli 216-223).
constexpr int kDomainSigterm = 224;  // + pairing index (4)

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::size_t col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  }
  double at(std::size_t row, const std::string& name) const { return rows.at(row).at(col(name)); }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) out.push_back(cell);
  return out;
}

Csv read_csv(const fs::path& path) {
  Csv c;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ": empty");
  c.header = split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const std::string& cell : split(line)) row.push_back(std::strtod(cell.c_str(), nullptr));
    if (row.size() != c.header.size()) {
      throw std::runtime_error(path.string() + ": row with " + std::to_string(row.size()) +
                               " values, header has " + std::to_string(c.header.size()));
    }
    c.rows.push_back(row);
  }
  return c;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(RecordColumns, FollowTheFieldListsWithTheirUnits) {
  const std::vector<std::string> want = {
      "seq[-]",      "stamp_ns[ns]", "q[0][m|rad]", "q[1][m|rad]", "q[2][m|rad]", "q[3][m|rad]",
      "q[4][m|rad]", "q[5][m|rad]",  "q[6][m|rad]", "q[7][m|rad]", "send_ns[ns]", "recv_ns[ns]"};
  EXPECT_EQ(record::topic_columns<msg::Measurement>(), want);
  const auto pong = record::topic_columns<msg::LatencyPong>();
  EXPECT_NE(std::find(pong.begin(), pong.end(), "payload.measurement_seq[-]"), pong.end());
  EXPECT_NE(std::find(pong.begin(), pong.end(), "payload.u[5][N|N*m]"), pong.end());
  const auto health = record::topic_columns<msg::Health>();
  EXPECT_EQ(health.front(), "service_id[-]");
  EXPECT_NE(std::find(health.begin(), health.end(), "last_error[text]"), health.end());
}

TEST(RecordColumns, TextIsOneQuotedColumnWhateverItHolds) {
  const fs::path d = fresh_dir("record_text");
  fs::create_directories(d);
  const fs::path path = d / "health.csv";
  {
    record::TopicCsv<msg::Health> file(path.string());
    msg::Health h{};
    h.service_id = 3;
    const std::string error = "deadline missed, 3 \"periods\"\nagain";
    std::copy(error.begin(), error.end(), h.last_error.begin());
    file.write(h, 7);
    h.last_error.fill('x');  // all 64 bytes, no terminating NUL
    file.write(h, 8);
    file.stop();
  }
  const std::string text = read_text(path);
  EXPECT_NE(text.find(",\"deadline missed, 3 \"\"periods\"\" again\","), std::string::npos) << text;
  EXPECT_NE(text.find(",\"" + std::string(64, 'x') + "\","), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << "header and two rows: " << text;
}

TEST(RecordColumns, EveryTopicWritesOneValuePerColumn) {
  const fs::path d = fresh_dir("record_columns");
  fs::create_directories(d);
  for (const TopicSpec& t : all_topics()) {
    msg::visit_kind(t.kind, [&]<class T>() {
      const fs::path path = d / (std::string(t.name.substr(6)) + ".csv");
      {
        record::TopicCsv<T> file(path.string());
        T m{};
        m.seq = 41;
        EXPECT_TRUE(file.write(m, 123));
        file.stop();
        EXPECT_FALSE(file.write(m, 124)) << "a stopped file takes nothing";
      }
      const Csv c = read_csv(path);  // throws when a row's width differs from the header's
      ASSERT_EQ(c.rows.size(), 1u) << t.name;
      EXPECT_EQ(c.at(0, "recv_ns[ns]"), 123.0);
      EXPECT_EQ(c.at(0, "seq[-]"), 41.0) << t.name;
    });
  }
}

// A small scenario and the messages of its run, as the services would publish them.
planning::Scenario small_scenario() {
  return planning::parse_scenario(util::ConfigNode::load_string(R"(
name: recorded
duration_s: 0.3
initial_zeta: [0, 0, 1, 0, 0, 0]
events:
  - {at_s: 0.1, type: fault, actuator: rotor3, loss: 0.3}
  - {at_s: 0.1, type: payload_attach, mass_kg: 0.15}
)",
                                                                "recorded.yaml"));
}

constexpr std::uint64_t kSteps = 300;
constexpr std::uint64_t kDroppedStatus = 50;  // best-effort: this one "was lost"
constexpr std::uint64_t kClippedStep = 120;   // the plant clips this command

planning::TrajectorySegment planned_move() {
  planning::Vec6 from, to;
  from << 0, 0, 1, 0, 0, 0;
  to << 0.1, 0, 1.05, 0.2, 0.1, -0.1;
  return planning::TrajectorySegment::rest_to_rest(0.06, 0.12, from, to);  // not k * 1e-9 s
}

std::array<double, 6> command_u(std::uint64_t k) {
  return {1.0 + k * 1e-3, 2.0, 3.0, 4.0, 0.01, -0.01};
}

using AnyMessage =
    std::variant<msg::Truth, msg::Measurement, msg::StateEstimate, msg::ActuatorCommand,
                 msg::ControllerStatus, msg::PlantFaultState, msg::TrajectorySegment>;

std::vector<AnyMessage> run_messages() {
  std::vector<AnyMessage> all;
  // Plan 1 as the planner sends it: the hold at the start, then the move. Plan 2 never
  // completes (one of its two segments): the reference must not follow it.
  auto segment = [](const planning::TrajectorySegment& seg, std::uint32_t plan, std::uint32_t id,
                    std::uint32_t count) {
    msg::TrajectorySegment ts{};
    ts.plan_id = plan;
    ts.segment_id = id;
    ts.segment_count = count;
    ts.t0_ns = std::llround(seg.t0_s * 1e9);
    ts.duration_ns = std::llround(seg.duration_s * 1e9);
    for (int i = 0; i < 6; ++i) {
      ts.p0[i] = seg.p0[i];
      ts.pf[i] = seg.pf[i];
    }
    return ts;
  };
  const planning::TrajectorySegment move = planned_move();
  all.push_back(segment(planning::TrajectorySegment::hold(0.0, move.p0), 1, 0, 2));
  all.push_back(segment(move, 1, 1, 2));
  all.push_back(segment(planning::TrajectorySegment::hold(0.0, move.pf), 2, 0, 2));
  msg::PlantFaultState fs{};
  fs.thrust_efficiency = {1, 1, 1, 1};
  fs.drag_ratio_gain = {1, 1, 1, 1};
  fs.torque_efficiency = {1, 1};
  all.push_back(fs);
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    const std::int64_t stamp = static_cast<std::int64_t>(k) * 1'000'000;
    msg::Truth t{};
    t.seq = k;
    t.stamp_ns = stamp;
    t.q = {k * 1e-4, 0, 1, 0, 0, 0, 0, 0};
    t.ee_position = {k * 1e-4, 0, 0.75};
    t.ee_rotation = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    if (k > 0) t.u_applied = command_u(k - 1);
    if (k == kClippedStep + 1) t.u_applied[0] = 0.5;
    all.push_back(t);
    all.push_back(msg::Measurement{k, stamp, {k * 1e-4 + 1e-3, 0, 1, 0, 0, 0, 0, 0}});
    msg::StateEstimate e{};
    e.measurement_seq = k;
    e.stamp_ns = stamp;
    e.q[0] = k * 2e-4;
    all.push_back(e);
    if (k == 94) {  // ahead of its time: it is picked by stamp, and the shuffle cannot delay it
      fs.stamp_ns = 100'000'000;
      fs.thrust_efficiency[2] = 0.7;
      fs.payload_attached = true;
      fs.payload_mass_kg = 0.15;
      fs.clip_count = 1;
      all.push_back(fs);
    }
    msg::ActuatorCommand c{};
    c.seq = k;
    c.stamp_ns = stamp;
    c.measurement_seq = k;
    c.u = command_u(k);
    all.push_back(c);
    if (k != kDroppedStatus) {
      msg::ControllerStatus s{};
      s.measurement_seq = k;
      s.tau_dis[2] = k * 0.01;
      s.tau_des[2] = k * 0.02;
      s.u_unclipped[0] = command_u(k)[0] + 0.5;  // the mixer asked for more than the guard let by
      s.attitude_ref = {k * 1e-5, -(k * 1e-5)};
      s.active_constraints = k % 3;
      s.qp_iterations = k % 5;
      s.guard_clips = k >= 200 ? 1 : 0;
      all.push_back(s);
    }
  }
  // Different topics arrive in any order: shuffle within windows of 24 messages (a few steps).
  std::mt19937 rng(7);
  for (std::size_t i = 0; i + 24 <= all.size(); i += 24) {
    std::shuffle(all.begin() + static_cast<long>(i), all.begin() + static_cast<long>(i + 24), rng);
  }
  return all;
}

// Every step written (decimation 1) into d; with the small scenario's events unless told not.
record::SimLayoutOptions layout_options(const fs::path& d, bool with_scenario = true) {
  record::SimLayoutOptions o;
  o.dir = d.string();
  o.decimation = 1;
  if (with_scenario) o.scenario = small_scenario();
  return o;
}

nlohmann::json read_metrics(const fs::path& d) {
  std::ifstream metrics(d / "metrics.json");
  return nlohmann::json::parse(metrics);
}

fs::path recorded_folder() {
  const fs::path d = fresh_dir("record_layout");
  record::SimLayoutWriter w(layout_options(d));
  for (const AnyMessage& m : run_messages()) std::visit([&](const auto& x) { w.on(x); }, m);
  w.finish({{"profile", "test"}, {"seed", 1}, {"noise", false}, {"faults", true}}, 0.3);
  const record::SimLayoutCounts c = w.counts();
  EXPECT_EQ(c.steps, kSteps);
  EXPECT_EQ(c.before_first_answer, 0u);
  EXPECT_EQ(c.without_truth, 0u);
  EXPECT_EQ(c.late, 0u);
  EXPECT_EQ(c.carried_status, 1u);
  EXPECT_EQ(c.carried_command, 0u);
  return d;
}

TEST(SimLayout, StepsLeaveInOrderEachWithItsOwnSamples) {
  const fs::path d = recorded_folder();
  for (sim::SignalGroup g : sim::kAllSignalGroups) {
    const Csv c = read_csv(d / sim::group_file_name(g));
    EXPECT_EQ(c.header, sim::group_columns(g)) << "the amsys-sim header";
    ASSERT_EQ(c.rows.size(), kSteps) << sim::group_file_name(g);
    for (std::uint64_t k = 0; k < kSteps; ++k) {
      ASSERT_EQ(c.at(k, "seq"), static_cast<double>(k));
      ASSERT_EQ(c.at(k, "t[s]"), util::plant_seconds(static_cast<std::int64_t>(k) * 1'000'000));
    }
  }
  const Csv truth = read_csv(d / "truth.csv");
  const Csv meas = read_csv(d / "measurement.csv");
  const Csv est = read_csv(d / "estimate.csv");
  const Csv cmd = read_csv(d / "command.csv");
  const Csv dob = read_csv(d / "dob.csv");
  const Csv faults = read_csv(d / "faults.csv");
  const Csv ref = read_csv(d / "reference.csv");
  const Csv cons = read_csv(d / "constraints.csv");
  planning::Trajectory plan(planning::TrajectorySegment::hold(0.0, planned_move().p0));
  plan.add(planned_move());
  for (std::uint64_t k = 0; k < kSteps; ++k) {
    EXPECT_DOUBLE_EQ(truth.at(k, "x[m]"), k * 1e-4);
    EXPECT_DOUBLE_EQ(meas.at(k, "x[m]"), k * 1e-4 + 1e-3);
    EXPECT_DOUBLE_EQ(est.at(k, "x[m]"), k * 2e-4);
    EXPECT_DOUBLE_EQ(cmd.at(k, "F1[N]"), command_u(k)[0]);
    const std::uint64_t status_k = k == kDroppedStatus ? k - 1 : k;  // carried
    EXPECT_DOUBLE_EQ(cmd.at(k, "F1_mix[N]"), command_u(status_k)[0] + 0.5) << k;
    EXPECT_DOUBLE_EQ(dob.at(k, "tau_dis_z[N]"), status_k * 0.01);
    EXPECT_DOUBLE_EQ(dob.at(k, "tau_des_z[N]"), status_k * 0.02);
    EXPECT_DOUBLE_EQ(ref.at(k, "theta_r[rad]"), status_k * 1e-5);
    const bool faulty = k >= 100;
    EXPECT_EQ(faults.at(k, "eff_rotor3[-]"), faulty ? 0.7 : 1.0) << k;
    EXPECT_EQ(faults.at(k, "payload[kg]"), faulty ? 0.15 : 0.0) << k;
    EXPECT_EQ(truth.at(k, "payload[kg]"), faulty ? 0.15 : 0.0) << k;
    const planning::ZetaReference r =
        plan.sample(util::plant_seconds(static_cast<std::int64_t>(k) * 1'000'000));
    // Bit for bit: segment times cross the topic in ns and come back as the same seconds.
    EXPECT_EQ(ref.at(k, "x_r[m]"), r.position[0]) << k;
    EXPECT_EQ(ref.at(k, "theta1_r[rad]"), r.position[4]) << k;
    EXPECT_EQ(ref.at(k, "xd_r[m/s]"), r.velocity[0]) << k;
    EXPECT_EQ(ref.at(k, "xdd_r[m/s^2]"), r.acceleration[0]) << k;
    EXPECT_EQ(cons.at(k, "active[-]"), static_cast<double>(status_k % 3));
    EXPECT_EQ(cons.at(k, "plant_clip[-]"), k == kClippedStep ? 1.0 : 0.0) << k;
    EXPECT_EQ(cons.at(k, "guard_clip[-]"), k == 200 ? 1.0 : 0.0) << k;
  }
  // The reference pose is FK of [ζ_r, θ = φ = 0]: at rest before the move, the hanging arm.
  EXPECT_NEAR(ref.at(0, "ee_z_r[m]"), 1.0 - 0.06 - 0.07 - 0.15, 1e-9);
  const nlohmann::json m = read_metrics(d);
  EXPECT_EQ(m["steps"], kSteps);
  EXPECT_EQ(m["scenario"], "recorded");
  EXPECT_EQ(m["run"]["recorder"]["steps_with_the_part_before"]["controller_status"], 1);
  EXPECT_EQ(m["run"]["recorder"]["trajectory_segments"], 3);
  EXPECT_EQ(m["clamps"]["plant_steps"], 1);
}

// One step as the recorder hears it: truth and measurement, then what the loop made of it.
struct StepParts {
  bool estimate = true, command = true, status = true;
};
void feed_step(record::SimLayoutWriter& w, std::uint64_t k, StepParts parts) {
  const std::int64_t stamp = static_cast<std::int64_t>(k) * 1'000'000;
  msg::Truth t{};
  t.seq = k;
  t.stamp_ns = stamp;
  w.on(t);
  w.on(msg::Measurement{k, stamp, {}});
  if (parts.estimate) {
    msg::StateEstimate e{};
    e.measurement_seq = k;
    e.stamp_ns = stamp;
    w.on(e);
  }
  if (parts.command) {
    msg::ActuatorCommand c{};
    c.measurement_seq = k;
    c.stamp_ns = stamp;
    w.on(c);
  }
  if (parts.status) {
    msg::ControllerStatus st{};
    st.measurement_seq = k;
    w.on(st);
  }
}

// Realtime: a period in which the controller (or the estimator) produced nothing for the
// measurement is written with the command (or estimate) before, and counted as such, not lost.
TEST(SimLayout, APeriodWithoutAFreshCommandOrEstimateIsWrittenAndCountedAsSuch) {
  const fs::path d = fresh_dir("record_no_fresh");
  record::SimLayoutWriter w(layout_options(d));
  constexpr std::uint64_t kNoCommand = 40, kNoEstimate = 70, kN = 200;
  for (std::uint64_t k = 0; k < kN; ++k) {
    const bool loop_answers = k >= 5;  // the plant's first 5 steps: the loop not answering yet
    if (k == kNoEstimate || !loop_answers) {
      feed_step(w, k, {false, false, false});  // the estimator produced nothing: nor the controller
    } else {
      feed_step(w, k, {true, k != kNoCommand, k != kNoCommand});
    }
  }
  w.finish({}, 0.2);
  const record::SimLayoutCounts c = w.counts();
  EXPECT_EQ(c.steps, kN - 5) << "every step with its truth and the loop answering is written";
  EXPECT_EQ(c.before_first_answer, 5u);
  EXPECT_EQ(c.without_truth, 0u) << "nothing was lost";
  EXPECT_EQ(c.carried_command, 2u) << "steps 40 and 70 fly on the command before";
  EXPECT_EQ(c.carried_estimate, 1u);
  const nlohmann::json rec = read_metrics(d)["run"]["recorder"];
  EXPECT_EQ(rec["steps_before_first_answer"], 5);
  EXPECT_EQ(rec["steps_without_truth"], 0);
  EXPECT_EQ(rec["steps_with_the_part_before"]["command"], 2);
}

// A sample for a step already written is a repeat when the step had that part (a lockstep
// re-send), late when the step went without it.
TEST(SimLayout, ASampleAfterItsStepIsARepeatOrLate) {
  const fs::path d = fresh_dir("record_repeat");
  record::SimLayoutWriter w(layout_options(d, /*with_scenario=*/false));
  constexpr std::uint64_t kNoStatus = 20, kN = 100;  // step 20 leaves once command 70 is in
  for (std::uint64_t k = 0; k < kN; ++k) feed_step(w, k, {true, true, k != kNoStatus});
  // Step 10 is long written: its measurement, estimate and command come again (a re-send), and
  // step 20's status comes only now.
  w.on(msg::Measurement{10, 10'000'000, {}});
  msg::StateEstimate e{};
  e.measurement_seq = 10;
  w.on(e);
  msg::ActuatorCommand c{};
  c.measurement_seq = 10;
  w.on(c);
  msg::ControllerStatus st{};
  st.measurement_seq = kNoStatus;
  w.on(st);
  w.finish({}, 0.1);
  const record::SimLayoutCounts n = w.counts();
  EXPECT_EQ(n.steps, kN);
  EXPECT_EQ(n.repeats, 3u);
  EXPECT_EQ(n.late, 1u);
  EXPECT_EQ(n.carried_status, 1u);
  EXPECT_EQ(n.to_json()["repeated_samples"], 3);
  EXPECT_EQ(n.to_json()["late_samples"], 1);
}

// The wall time in metrics.json is the stepping loop's (first to last truth received), not the
// recorder's whole run, which in lockstep includes the wait for every writer and the start
// barrier.
TEST(SimLayout, WallTimeIsFromTheFirstToTheLastTruth) {
  const fs::path d = fresh_dir("record_wall");
  record::SimLayoutWriter w(layout_options(d));
  constexpr std::uint64_t kN = 100;
  for (std::uint64_t k = 0; k < kN; ++k) {
    if (k == kN / 2) std::this_thread::sleep_for(std::chrono::milliseconds(30));
    feed_step(w, k, {});
  }
  w.finish({}, 1000.0);  // the recorder's whole run: not what the loop took
  const nlohmann::json m = read_metrics(d);
  const double wall = m["wall_time_s"];
  EXPECT_GE(wall, 0.030);
  EXPECT_LT(wall, 100.0);
  EXPECT_NEAR(m["real_time_factor"].get<double>(),
              m["steps"].get<double>() * m["period_s"].get<double>() / wall, 1e-9);
}

TEST(SimLayout, AmsysReportReadsTheRecordedFolder) {
  const fs::path d = recorded_folder();
  const auto r = test::run(test::bin("amsys-report") + " " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* f : {"fig_faults.png", "fig_quadrotor.png", "fig_task_space.png",
                        "fig_inputs.png", "summary.md"}) {
    EXPECT_TRUE(fs::exists(d / f)) << f;
  }
  std::ifstream summary(d / "summary.md");
  const std::string text((std::istreambuf_iterator<char>(summary)), {});
  EXPECT_NE(text.find("Scenario **recorded**"), std::string::npos) << text;
}

struct Pairing {
  Vendor publisher;
  Vendor recorder;
};
const Pairing kPairings[] = {{Vendor::fastdds, Vendor::fastdds},
                             {Vendor::cyclonedds, Vendor::cyclonedds},
                             {Vendor::fastdds, Vendor::cyclonedds},
                             {Vendor::cyclonedds, Vendor::fastdds}};

class RecordSigterm : public ::testing::TestWithParam<int> {};

TEST_P(RecordSigterm, LockstepSamplesBeforeTheSignalAreAllInTheCsv) {
  const Pairing pair = kPairings[GetParam()];
  const int domain = kDomainSigterm + GetParam();
  const fs::path d = fresh_dir("record_sigterm_" + std::to_string(GetParam()));
  const std::string log = d.string() + ".log";
  test::Child recorder(
      {test::bin("amsys-record"), "--out", d.string(), "--mode", "lockstep", "--topics",
       "measurement", "--no-sim-layout", "--dds", std::string(vendor_name(pair.recorder)),
       "--domain", std::to_string(domain)},
      log);
  ParticipantConfig config;
  config.vendor = pair.publisher;
  config.domain = domain;
  config.mode = LoopMode::lockstep;
  auto participant = Participant::create(config);
  auto writer = participant->writer<msg::Measurement>(TopicId::measurement);
  ASSERT_TRUE(writer->wait_for_match(15s)) << "the recorder's reader never matched";
  // Matching is not symmetric: wait until the recorder has matched this writer too (it logs it),
  // or its first samples would be dropped by a reader that does not know the writer yet.
  const auto until = std::chrono::steady_clock::now() + 15s;
  while (read_text(log).find("amsys/measurement: 1 writer(s) matched") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), until) << read_text(log);
    std::this_thread::sleep_for(20ms);
  }
  // Cyclone DDS's reliable reader takes a volatile writer's samples from the first heartbeat it
  // has seen on; give that heartbeat time to arrive (the test is about the signal, not discovery).
  std::this_thread::sleep_for(300ms);

  // 2000 samples at about 4 kHz, then a stream that goes on while the signal arrives.
  std::atomic<std::uint64_t> published{0};
  std::atomic<bool> stop{false};
  std::thread stream([&] {
    msg::Measurement m{};
    auto next = std::chrono::steady_clock::now();
    for (std::uint64_t k = 0; !stop.load(); ++k) {
      m.seq = k;
      m.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
      m.q[0] = static_cast<double>(k);
      writer->write(m);
      published.store(k + 1);
      next += 250us;
      std::this_thread::sleep_until(next);
    }
  });
  while (published.load() < 2000) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(400ms);
  recorder.signal(SIGTERM);
  std::this_thread::sleep_for(100ms);
  stop.store(true);
  stream.join();
  EXPECT_EQ(recorder.wait(), 0) << read_text(log);

  // What the recorder took before the signal is what it says it took (a busy machine delays
  // delivery, so the count is compared with the recorder's own, not with what was published).
  const std::string text = read_text(log);
  const std::string tag = "amsys_measurement.csv: ";
  const std::size_t at = text.find(tag);
  ASSERT_NE(at, std::string::npos) << "no row count in the log:\n" << text;
  const std::size_t taken = std::stoul(text.substr(at + tag.size()));
  const Csv c = read_csv(d / "amsys_measurement.csv");
  ASSERT_EQ(c.rows.size(), taken) << "rows in the CSV against rows taken\n" << text;
  // A recording of a few samples would show nothing; 2000 were published 400 ms before it.
  ASSERT_GE(taken, 1000u) << text;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    ASSERT_EQ(c.at(i, "seq[-]"), static_cast<double>(i)) << "gap or repeat at row " << i;
    ASSERT_EQ(c.at(i, "q[0][m|rad]"), static_cast<double>(i));
  }
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairings, RecordSigterm, ::testing::Range(0, 4),
                         [](const auto& info) {
                           const Pairing p = kPairings[info.param];
                           return "pub_" + std::string(vendor_name(p.publisher)) + "_record_" +
                                  std::string(vendor_name(p.recorder));
                         });

}  // namespace
