// Deadline, liveliness and durability behave as the design needs, per vendor and across vendors.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "amsys/transport/message_json.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/system.hpp"
#include "directions.hpp"
#include "fill.hpp"
#include "process.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

using test::Direction;
using test::kDirections;

std::string direction_name(const ::testing::TestParamInfo<int>& info) {
  return test::direction_name(kDirections[info.param]);
}

std::unique_ptr<Participant> participant_on(Vendor v, int domain) {
  ParticipantConfig c;
  c.vendor = v;
  c.domain = domain;
  return Participant::create(c);
}

class Deadline : public ::testing::TestWithParam<int> {};

TEST_P(Deadline, QuietAtOneKilohertzAndFiresWithinThreePeriodsAfterTheWriterStops) {
  const Direction dir = kDirections[GetParam()];
  const int domain = 170 + GetParam();
  auto pw = participant_on(dir.writer, domain);
  auto pr = participant_on(dir.reader, domain);
  const auto deadline = topic_qos(TopicId::measurement).deadline;  // 3 control periods
  std::atomic<std::int64_t> first_miss_ns{0};
  std::atomic<std::uint64_t> misses{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<bool> stopped{false};
  std::atomic<std::uint64_t> misses_while_flowing{0};
  std::atomic<std::uint64_t> genuine_gaps{0};
  std::atomic<std::int64_t> last_rx_ns{0};
  auto reader = pr->reader<msg::Measurement>(
      TopicId::measurement,
      {.on_data =
           [&](const msg::Measurement&) {
             received.fetch_add(1);
             last_rx_ns.store(util::monotonic_ns());
           },
       .events = {
           .on_deadline_missed =
               [&](std::uint64_t) {
                 misses.fetch_add(1);
                 if (!stopped.load()) {
                   // Spurious: data was still arriving within the deadline. A longer gap
                   // (the VM preempting the writer) is a genuine miss, counted apart.
                   const std::int64_t gap = util::monotonic_ns() - last_rx_ns.load();
                   if (received.load() <= 200) return;
                   (gap < deadline.count() ? misses_while_flowing : genuine_gaps).fetch_add(1);
                 } else {
                   std::int64_t zero = 0;
                   first_miss_ns.compare_exchange_strong(zero, util::monotonic_ns());
                 }
               },
           .on_liveliness_changed = {},
           .on_matched = {}}});
  auto writer = pw->writer<msg::Measurement>(TopicId::measurement);
  ASSERT_TRUE(writer->wait_for_match(10s));
  ASSERT_TRUE(reader->wait_for_match(10s));

  msg::Measurement m{};
  const int periods = 2500;
  auto next = std::chrono::steady_clock::now();
  std::int64_t last_write_ns = 0;
  for (int i = 0; i < periods; ++i) {
    m.seq = static_cast<std::uint64_t>(i);
    writer->write(m);
    last_write_ns = util::monotonic_ns();
    next += 1ms;
    std::this_thread::sleep_until(next);
  }
  stopped.store(true);
  std::this_thread::sleep_for(200ms);

  const double flowing_periods = periods - 200.0;
  const double spurious = static_cast<double>(misses_while_flowing.load()) / flowing_periods;
  std::printf(
      "%s -> %s: received %llu of %d, spurious deadline events %llu (%.3f %% of periods), "
      "genuine gaps of more than one deadline %llu\n",
      std::string(vendor_name(dir.writer)).c_str(), std::string(vendor_name(dir.reader)).c_str(),
      static_cast<unsigned long long>(received.load()), periods,
      static_cast<unsigned long long>(misses_while_flowing.load()), spurious * 100,
      static_cast<unsigned long long>(genuine_gaps.load()));
  EXPECT_GT(received.load(), static_cast<std::uint64_t>(periods * 0.9));
  EXPECT_LT(spurious, 0.005);
  ASSERT_GT(first_miss_ns.load(), 0) << "no deadline event after the writer stopped";
  const auto delay = std::chrono::nanoseconds(first_miss_ns.load() - last_write_ns);
  std::printf("first deadline event %.2f ms after the last sample (deadline %.1f ms)\n",
              delay.count() / 1e6, deadline.count() / 1e6);
  EXPECT_GE(delay, deadline) << "the deadline event came before the deadline had passed";
  EXPECT_LE(delay, 3 * deadline);
}

INSTANTIATE_TEST_SUITE_P(AllDirections, Deadline, ::testing::Range(0, 4), direction_name);

class Liveliness : public ::testing::TestWithParam<int> {};

TEST_P(Liveliness, KilledWriterProcessIsReportedLostWithinOneSecond) {
  const Direction dir = kDirections[GetParam()];
  const int domain = 180 + GetParam();
  auto pr = participant_on(dir.reader, domain);
  std::atomic<int> alive{0};
  std::atomic<std::int64_t> lost_ns{0};
  std::atomic<bool> killed{false};
  auto reader = pr->reader<msg::StateEstimate>(TopicId::state_estimate,
                                               {.on_data = {},
                                                .events = {.on_deadline_missed = {},
                                                           .on_liveliness_changed =
                                                               [&](int a, int) {
                                                                 alive.store(a);
                                                                 if (killed.load() && a == 0) {
                                                                   std::int64_t zero = 0;
                                                                   lost_ns.compare_exchange_strong(
                                                                       zero, util::monotonic_ns());
                                                                 }
                                                               },
                                                           .on_matched = {}}});
  test::Child writer({test::bin("amsys-topic"), "pub", "state_estimate", "{}", "--rate", "200",
                      "--count", "0", "--wait", "0", "--dds", std::string(vendor_name(dir.writer)),
                      "--domain", std::to_string(domain)});
  for (int i = 0; i < 1000 && alive.load() < 1; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(alive.load(), 1) << "writer never became alive";
  std::this_thread::sleep_for(500ms);
  killed.store(true);
  const std::int64_t kill_ns = util::monotonic_ns();
  writer.signal(SIGKILL);
  writer.wait();
  for (int i = 0; i < 300 && lost_ns.load() == 0; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_GT(lost_ns.load(), 0) << "liveliness loss not reported within 3 s";
  const double seconds = (lost_ns.load() - kill_ns) / 1e9;
  std::printf("liveliness lost reported %.3f s after SIGKILL\n", seconds);
  EXPECT_LT(seconds, 1.0);
}

INSTANTIATE_TEST_SUITE_P(AllDirections, Liveliness, ::testing::Range(0, 4), direction_name);

class Durability : public ::testing::TestWithParam<int> {};

TEST_P(Durability, LateJoiningReaderInAnotherProcessGetsTheLastSample) {
  const Direction dir = kDirections[GetParam()];
  const int domain = 190 + GetParam();
  auto pw = participant_on(dir.writer, domain);
  auto writer = pw->writer<msg::PlantFaultState>(TopicId::plant_fault_state);
  const msg::PlantFaultState first = test::filled<msg::PlantFaultState>(3);
  const msg::PlantFaultState last = test::filled<msg::PlantFaultState>(7);
  writer->write(first);
  writer->write(last);
  std::this_thread::sleep_for(300ms);
  const std::string out = ::testing::TempDir() + "late_" + std::to_string(domain) + ".json";
  test::Child echo(
      {test::bin("amsys-topic"), "echo", "plant_fault_state", "--json", "--count", "1", "--timeout",
       "10", "--dds", std::string(vendor_name(dir.reader)), "--domain", std::to_string(domain)},
      out);
  ASSERT_EQ(echo.wait(), 0) << "late joiner received nothing";
  std::ifstream in(out);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(from_json<msg::PlantFaultState>(nlohmann::json::parse(line)), last) << line;
}

INSTANTIATE_TEST_SUITE_P(AllDirections, Durability, ::testing::Range(0, 4), direction_name);

// Transient-local topics that carry a schedule (fault commands, payload events, goals) keep their
// whole history depth for a late joiner, not just the last sample: the plant that starts after the
// supervisor must see every scheduled event.
class DurableHistory : public ::testing::TestWithParam<int> {};

TEST_P(DurableHistory, LateJoiningReaderGetsEveryKeptSampleInOrder) {
  const Direction dir = kDirections[GetParam()];
  const int domain = 160 + GetParam();
  auto pw = participant_on(dir.writer, domain);
  auto writer = pw->writer<msg::FaultCommand>(TopicId::fault_command);
  constexpr int kCount = 5;
  for (int i = 0; i < kCount; ++i) {
    msg::FaultCommand c{};
    c.seq = static_cast<std::uint64_t>(i);
    c.command_id = static_cast<std::uint32_t>(1001 + i);
    c.actuator = static_cast<std::uint8_t>(i % 6);
    c.loss = 0.1 * i;
    c.drag_ratio_gain = 1.0;
    c.at_ns = 1'000'000'000LL * i;
    writer->write(c);
  }
  std::this_thread::sleep_for(300ms);
  const std::string out = ::testing::TempDir() + "history_" + std::to_string(domain) + ".json";
  test::Child echo({test::bin("amsys-topic"), "echo", "fault_command", "--json", "--count",
                    std::to_string(kCount), "--timeout", "10", "--dds",
                    std::string(vendor_name(dir.reader)), "--domain", std::to_string(domain)},
                   out);
  EXPECT_EQ(echo.wait(), 0) << "late joiner did not receive all " << kCount << " commands";
  std::ifstream in(out);
  std::string line;
  std::vector<std::uint32_t> ids;
  while (std::getline(in, line)) {
    ids.push_back(from_json<msg::FaultCommand>(nlohmann::json::parse(line)).command_id);
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{1001, 1002, 1003, 1004, 1005}));
}

INSTANTIATE_TEST_SUITE_P(AllDirections, DurableHistory, ::testing::Range(0, 4), direction_name);

// In lockstep the recorded control-rate topics are transient-local with kLockstepHistoryDepth
// samples: a reader whose side of the match completes after the writer has begun writing (the
// plant's start barrier counts readers from the writer's side) still gets every sample.
class LockstepHistory : public ::testing::TestWithParam<int> {};

TEST_P(LockstepHistory, ReaderMatchedAfterTheFirstWritesGetsEverySampleInOrder) {
  const Direction dir = kDirections[GetParam()];
  const int domain = 174 + GetParam();
  auto config = [&](Vendor v) {
    ParticipantConfig c;
    c.vendor = v;
    c.domain = domain;
    c.mode = LoopMode::lockstep;
    return c;
  };
  auto pw = Participant::create(config(dir.writer));
  auto writer = pw->writer<msg::Truth>(TopicId::truth);
  constexpr std::uint64_t kCount = kLockstepAckEvery;  // what the plant writes between its waits
  for (std::uint64_t k = 0; k < kCount; ++k) {
    msg::Truth t{};
    t.seq = k;
    t.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;
    writer->write(t);
  }
  std::mutex m;
  std::vector<std::uint64_t> got;
  auto pr = Participant::create(config(dir.reader));
  auto reader = pr->reader<msg::Truth>(TopicId::truth, {.on_data = [&](const msg::Truth& t) {
                                         std::lock_guard lock(m);
                                         got.push_back(t.seq);
                                       }});
  ASSERT_TRUE(writer->wait_for_match(10s));
  EXPECT_TRUE(writer->wait_for_acks(10s)) << "the late reader did not acknowledge the history";
  std::vector<std::uint64_t> expected(kCount);
  for (std::uint64_t k = 0; k < kCount; ++k) expected[k] = k;
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  for (;;) {
    {
      std::lock_guard lock(m);
      if (got.size() >= kCount || std::chrono::steady_clock::now() > deadline) break;
    }
    std::this_thread::sleep_for(20ms);
  }
  std::lock_guard lock(m);
  EXPECT_EQ(got, expected);
}

INSTANTIATE_TEST_SUITE_P(AllDirections, LockstepHistory, ::testing::Range(0, 4), direction_name);

}  // namespace

namespace {

// The source timestamp a reader gets with each sample is the writer's clock at the write: the
// supervisor tells its own delays from the writer's by it (runtime::HealthTracker).
class SourceTimestamp : public ::testing::TestWithParam<int> {};

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

TEST_P(SourceTimestamp, IsTheWritersClockAtTheWrite) {
  const Direction dir = kDirections[GetParam()];
  const int domain = 164 + GetParam();
  auto pw = participant_on(dir.writer, domain);
  auto pr = participant_on(dir.reader, domain);
  std::mutex m;
  std::vector<std::pair<std::uint64_t, std::int64_t>> got;  // seq, source_ns
  std::vector<std::int64_t> written(200, 0);
  auto reader = pr->reader<msg::Measurement>(
      TopicId::measurement,
      {.events = {}, .on_data_info = [&](const msg::Measurement& x, const SampleInfo& info) {
         std::lock_guard lock(m);
         got.emplace_back(x.seq, info.source_ns);
       }});
  auto writer = pw->writer<msg::Measurement>(TopicId::measurement);
  ASSERT_TRUE(writer->wait_for_match(10s));
  ASSERT_TRUE(reader->wait_for_match(10s));
  std::this_thread::sleep_for(200ms);  // best effort: let discovery settle both ways
  for (std::uint64_t k = 0; k < written.size(); ++k) {
    msg::Measurement x{};
    x.seq = k;
    written[k] = realtime_ns();
    writer->write(x);
    std::this_thread::sleep_for(k % 20 == 19 ? 30ms : 2ms);  // now and then a longer gap
  }
  std::this_thread::sleep_for(200ms);
  std::lock_guard lock(m);
  ASSERT_GT(got.size(), written.size() / 2) << "too few samples arrived";
  for (const auto& [seq, source_ns] : got) {
    ASSERT_LT(seq, written.size());
    // Stamped between the clock read just before write() and 5 ms after it.
    EXPECT_GE(source_ns, written[seq]) << "seq " << seq;
    EXPECT_LT(source_ns - written[seq], 5'000'000) << "seq " << seq;
  }
}

INSTANTIATE_TEST_SUITE_P(AllDirections, SourceTimestamp, ::testing::Range(0, 4), direction_name);

}  // namespace
