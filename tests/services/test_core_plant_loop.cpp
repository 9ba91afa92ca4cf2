// runtime::PlantLoop and runtime::FailsafeLog without DDS: the plant's lockstep protocol (publish
// measurement k, step once the answer to k is in, re-send a measurement whose answer seems lost,
// give up on it after a while, pace to the readers' acknowledgments) and what the plant says of
// its failsafe. The other side of the loop is a thread of this test that answers each
// measurement with the hover command, the way the estimator and the controller would.
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "amsys/model/actuators.hpp"
#include "amsys/runtime/convert.hpp"
#include "amsys/runtime/plant_loop.hpp"

using namespace amsys;
using namespace std::chrono_literals;

namespace {

// Answers measurements in another thread; `answer(seq)` says whether (and how often) to answer.
class Answerer {
 public:
  explicit Answerer(runtime::PlantLoop*& loop, std::function<int(std::uint64_t)> answers)
      : loop_(loop), answers_(std::move(answers)), thread_([this] { run(); }) {}
  ~Answerer() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void take(const msg::Measurement& m) {
    {
      std::lock_guard lock(m_);
      queue_.push_back(m);
    }
    cv_.notify_all();
  }

 private:
  void run() {
    const model::Vec6 u = model::hover_inputs(model::default_vehicle_params(), false);
    std::unique_lock lock(m_);
    while (true) {
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      const msg::Measurement meas = queue_.front();
      queue_.pop_front();
      const int n = answers_(meas.seq);
      lock.unlock();
      for (int i = 0; i < n; ++i) {
        msg::ActuatorCommand c{};
        c.measurement_seq = meas.seq;
        c.stamp_ns = meas.stamp_ns;
        for (int j = 0; j < 6; ++j) c.u[static_cast<std::size_t>(j)] = u[j];
        loop_->on_command(c);
      }
      lock.lock();
    }
  }
  runtime::PlantLoop*& loop_;
  std::function<int(std::uint64_t)> answers_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<msg::Measurement> queue_;
  bool stop_ = false;
  std::thread thread_;
};

struct Published {
  std::mutex m;
  std::vector<std::uint64_t> measurements, truths, resent;
  int ack_waits = 0;
};

struct Harness {
  model::VehicleParams vehicle = model::default_vehicle_params();
  runtime::PlantNode node{vehicle, model::PlantOptions{}, runtime::FailsafeOptions{}};
  Published out;
  runtime::PlantLoop* loop_ptr = nullptr;
  runtime::PlantLoop loop;
  Answerer answerer;  // after the loop: its thread is joined before the loop goes

  Harness(runtime::PlantLoopOptions o, std::function<int(std::uint64_t)> answers)
      : loop(node, port(), o), answerer(loop_ptr, std::move(answers)) {
    loop_ptr = &loop;
  }
  runtime::PlantPort port() {
    return {.publish =
                [this](const model::PlantSample& y) {
                  {
                    std::lock_guard lock(out.m);
                    out.measurements.push_back(y.seq);
                    out.truths.push_back(y.seq);
                  }
                  answerer.take(runtime::measurement_message(y));
                },
            .resend =
                [this](const model::PlantSample& y) {
                  {
                    std::lock_guard lock(out.m);
                    out.resent.push_back(y.seq);
                  }
                  answerer.take(runtime::measurement_message(y));
                },
            .publish_state = [](const msg::PlantFaultState&) {},
            .wait_for_acks =
                [this](std::chrono::nanoseconds) {
                  std::lock_guard lock(out.m);
                  ++out.ack_waits;
                  return true;
                }};
  }
  void run() {
    loop.run([] { return false; });
  }
};

runtime::PlantLoopOptions lockstep(std::uint64_t steps) {
  runtime::PlantLoopOptions o;
  o.lockstep = true;
  o.steps = steps;
  o.ack_every = 64;
  o.resend_after = 20ms;
  o.give_up = 200ms;
  return o;
}

}  // namespace

// Every measurement goes out once, in order; the plant steps once per answer; it waits for the
// readers' acknowledgments every ack_every steps, and only then.
TEST(PlantLoopLockstep, StepsOncePerAnswerAndPacesToAcknowledgments) {
  Harness h(lockstep(1000), [](std::uint64_t) { return 1; });
  h.run();
  const runtime::PlantLoopCounts n = h.loop.counts();
  EXPECT_EQ(n.steps, 1000u);
  EXPECT_EQ(n.resends, 0u);
  EXPECT_EQ(n.lockstep_misses, 0u);
  EXPECT_EQ(h.node.last().seq, 1000u);
  std::lock_guard lock(h.out.m);
  ASSERT_EQ(h.out.measurements.size(), 1000u) << "measurements 0..999, none after the last step";
  for (std::size_t k = 0; k < h.out.measurements.size(); ++k) {
    ASSERT_EQ(h.out.measurements[k], k);
    ASSERT_EQ(h.out.truths[k], k);
  }
  EXPECT_EQ(h.out.ack_waits, 15) << "at steps 64, 128, ..., 960";
}

// A duplicated answer is stale once the plant has stepped: counted, never applied twice.
TEST(PlantLoopLockstep, DuplicateAnswersAreStaleAndNotApplied) {
  Harness h(lockstep(300), [](std::uint64_t seq) { return seq % 10 == 3 ? 2 : 1; });
  h.run();
  const runtime::PlantLoopCounts n = h.loop.counts();
  EXPECT_EQ(n.steps, 300u);
  EXPECT_EQ(h.node.last().seq, 300u);
  EXPECT_EQ(n.stale_commands, 30u);
}

// An answer that does not come: the measurement alone is sent again (not the truth, which its
// reliable readers would count as late), and once answered the loop goes on.
TEST(PlantLoopLockstep, LostAnswerIsAskedForAgainWithTheMeasurementOnly) {
  std::atomic<int> asked_for_5{0};
  Harness h(lockstep(20),
            [&](std::uint64_t seq) { return seq == 5 && asked_for_5++ == 0 ? 0 : 1; });
  h.run();
  const runtime::PlantLoopCounts n = h.loop.counts();
  EXPECT_EQ(n.steps, 20u);
  EXPECT_EQ(n.resends, 1u);
  EXPECT_EQ(n.lockstep_misses, 0u);
  std::lock_guard lock(h.out.m);
  EXPECT_EQ(h.out.resent, std::vector<std::uint64_t>{5});
  EXPECT_EQ(h.out.truths.size(), 20u);
}

// A measurement never answered: after give_up the plant steps with the last valid command and
// counts a miss; the run still completes.
TEST(PlantLoopLockstep, NeverAnsweredMeasurementIsGivenUpOnAndCounted) {
  Harness h(lockstep(12), [](std::uint64_t seq) { return seq == 7 ? 0 : 1; });
  h.run();
  const runtime::PlantLoopCounts n = h.loop.counts();
  EXPECT_EQ(n.steps, 12u);
  EXPECT_EQ(n.lockstep_misses, 1u);
  EXPECT_EQ(n.resends, 9u) << "every resend_after until give_up";
}

// A command before the first measurement answers nothing of this run.
TEST(PlantLoopLockstep, CommandBeforeTheFirstMeasurementIsStale) {
  Harness h(lockstep(5), [](std::uint64_t) { return 1; });
  msg::ActuatorCommand early{};
  h.loop.on_command(early);
  EXPECT_EQ(h.loop.counts().stale_commands, 1u);
  EXPECT_EQ(h.node.last().seq, 0u) << "the plant did not step on it";
  h.run();
  EXPECT_EQ(h.loop.counts().steps, 5u);
}

// What the plant logs of its failsafe: a hold (the first and every 100th), a safe descent and its
// end always; a hold that ends within the grace only if its start was logged.
TEST(FailsafeLog, SaysHoldDescentAndReturn) {
  const model::VehicleParams v = model::default_vehicle_params();
  runtime::FailsafeOptions fo;
  model::PlantOptions po;
  po.noise = false;
  runtime::PlantNode node(v, po, fo);
  runtime::FailsafeLog log;
  const model::Vec6 u = model::hover_inputs(v, false);
  std::vector<std::string> lines;
  auto step = [&](bool command) {
    if (command) node.on_command(u, node.plant().time());
    node.step(node.plant().time(), true);
    const std::string line = log.after_step(node, node.last().t);
    if (!line.empty()) lines.push_back(line);
  };
  for (int k = 0; k < 10; ++k) step(true);
  EXPECT_TRUE(lines.empty());
  for (int k = 0; k < 5; ++k) step(false);  // past the 3 ms deadline: holding
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("holding the last valid command (holds so far: 1)"), std::string::npos)
      << lines[0];
  step(true);  // back within the grace
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_NE(lines[1].find("hold ended"), std::string::npos) << lines[1];
  // Silent again past deadline + grace: the second hold is not logged (only the first and every
  // 100th are), the safe descent is.
  for (int k = 0; k < 40; ++k) step(false);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[2].find("failsafe safe descent"), std::string::npos) << lines[2];
  EXPECT_EQ(node.missed_deadlines(), 2u);
  step(true);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_NE(lines[3].find("leaving the safe descent"), std::string::npos) << lines[3];
}
