// amsys-latency ping: round-trip latency between two processes pinned to two cores, each on its
// own DDS vendor, with the control path's real Measurement and ActuatorCommand as payload.
// amsys-latency wakeup: how late a periodic thread wakes up on this machine (no DDS), the floor
// under every missed deadline of the realtime loop.
// amsys-latency loop: the five services' realtime loop alone; the plant's loop latency table
// (latency_loop.hpp).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "amsys/transport/transport.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/signals.hpp"
#include "amsys/util/system.hpp"
#include "latency_loop.hpp"

namespace {

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

constexpr std::uint64_t kStopSeq = ~0ULL;  // tells the pong process to exit

struct PingOptions {
  std::string ping_dds = "fastdds";
  std::string pong_dds = "fastdds";
  double rate = 1000.0;
  long count = 10000;
  long warmup = 500;
  int ping_cpu = 0;
  int pong_cpu = 1;
  std::string json_file;
  bool realtime = false;
  bool no_idle = false;
};

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return NAN;
  const double rank = p / 100.0 * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (rank - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

// --no-idle: /dev/cpu_dma_latency at 0 for this process's life, as the services' flag.
void hold_no_idle(bool no_idle) {
  std::string why;
  if (no_idle && !util::try_hold_cpu_dma_latency_zero(why)) {
    std::fprintf(stderr, "amsys-latency: --no-idle: %s\n", why.c_str());
  }
}

int run_pong(const util::CommonOptions& o, int cpu, bool realtime, bool no_idle) {
  util::pin_to_cpu(cpu);  // before DDS starts its threads, so they inherit the core
  if (realtime) util::try_realtime_priority(80);
  hold_no_idle(no_idle);
  ParticipantConfig config = make_participant_config(o.dds, o.domain, "", "amsys-latency-pong");
  config.security = security_config(o.security, o.security_identity, "operator");
  auto participant = Participant::create(config);
  auto writer = participant->writer<msg::LatencyPong>(TopicId::latency_pong);
  std::atomic<bool> stop{false};
  std::atomic<std::int64_t> last_ns{util::monotonic_ns()};
  msg::LatencyPong pong{};
  auto reader = participant->reader<msg::LatencyPing>(
      TopicId::latency_ping, {.on_data = [&](const msg::LatencyPing& ping) {
        last_ns.store(util::monotonic_ns());
        if (ping.seq == kStopSeq) {
          stop.store(true);
          return;
        }
        pong.seq = ping.seq;
        pong.send_ns = ping.send_ns;
        pong.payload.seq = ping.payload.seq;
        pong.payload.stamp_ns = ping.payload.stamp_ns;
        pong.payload.measurement_seq = ping.payload.seq;
        for (int i = 0; i < 6; ++i) pong.payload.u[i] = ping.payload.q[i];
        writer->write(pong);
      }});
  // Bounded: exits on the stop message, a signal, or 20 s without a ping.
  while (!stop.load() && !util::shutdown_requested() &&
         util::monotonic_ns() - last_ns.load() < 20'000'000'000LL) {
    std::this_thread::sleep_for(10ms);
  }
  return kExitOk;
}

void check_ping_options(const PingOptions& p) {
  if (p.count <= 0) throw UsageError("--count must be positive");
  if (p.rate < 0) throw UsageError("--rate must not be negative");
  parse_vendor(p.ping_dds);
  parse_vendor(p.pong_dds);
}

// Forks this executable as `pong` on its own vendor and core; returns the child's pid.
pid_t start_pong(const util::CommonOptions& o, const PingOptions& p, const char* self) {
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error("fork failed");
  if (child == 0) {
    const std::string domain = std::to_string(o.domain), cpu = std::to_string(p.pong_cpu);
    std::vector<const char*> args{
        self,           "pong",  "--dds",     p.pong_dds.c_str(), "--domain",
        domain.c_str(), "--cpu", cpu.c_str(), "--log-level",      o.log_level.c_str()};
    if (p.realtime) args.push_back("--realtime");
    if (p.no_idle) args.push_back("--no-idle");
    if (!o.security.empty()) {
      args.insert(args.begin() + 2, {"--security", o.security.c_str()});
      if (!o.security_identity.empty()) {
        args.insert(args.begin() + 4, {"--security-identity", o.security_identity.c_str()});
      }
    }
    args.push_back(nullptr);
    execv("/proc/self/exe", const_cast<char* const*>(args.data()));
    _exit(127);
  }
  return child;
}

// Sends the stop message and waits up to 3 s for the pong process to exit, then terminates it.
void stop_pong(Writer<msg::LatencyPing>& writer, pid_t child) {
  msg::LatencyPing stop{};
  stop.seq = kStopSeq;
  for (int i = 0; i < 5; ++i) writer.write(stop);
  int status = 0;
  for (int i = 0; i < 300 && waitpid(child, &status, WNOHANG) == 0; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  if (waitpid(child, &status, WNOHANG) == 0) {
    kill(child, SIGTERM);
    waitpid(child, &status, 0);
  }
}

// The newest pong, handed from the reader's callback thread to the ping loop.
class PongMailbox {
 public:
  void put(const msg::LatencyPong& pong) {
    const std::int64_t now = util::monotonic_ns();
    std::lock_guard lock(mutex_);
    answered_ = pong.seq;
    answered_ns_ = now - pong.send_ns;
    changed_.notify_all();
  }

  // The round trip of ping `seq` in ns; nullopt when its pong does not come within `timeout`.
  std::optional<std::int64_t> wait_for(std::uint64_t seq, std::chrono::nanoseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!changed_.wait_for(lock, timeout, [&] { return answered_ == seq; })) return std::nullopt;
    return answered_ns_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t answered_ = ~0ULL - 1;
  std::int64_t answered_ns_ = 0;
};

struct RoundTrips {
  std::vector<double> rtt_us;  // sorted
  long lost = 0;
};

RoundTrips measure_round_trips(Writer<msg::LatencyPing>& writer, PongMailbox& pongs,
                               const PingOptions& p) {
  const auto period = p.rate > 0 ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::duration<double>(1.0 / p.rate))
                                 : 0ns;
  RoundTrips out;
  out.rtt_us.reserve(static_cast<std::size_t>(p.count));
  msg::LatencyPing ping{};
  for (int i = 0; i < 8; ++i) ping.payload.q[i] = 0.1 * i;
  auto next = std::chrono::steady_clock::now();
  const long total = p.warmup + p.count;
  for (long i = 0; i < total && !util::shutdown_requested(); ++i) {
    ping.seq = static_cast<std::uint64_t>(i);
    ping.payload.seq = ping.seq;
    ping.send_ns = util::monotonic_ns();
    writer.write(ping);
    const std::optional<std::int64_t> rtt_ns = pongs.wait_for(ping.seq, 1s);
    if (i >= p.warmup) {
      if (rtt_ns) {
        out.rtt_us.push_back(static_cast<double>(*rtt_ns) / 1000.0);
      } else {
        ++out.lost;
      }
    }
    if (period.count() > 0) {
      next += period;
      std::this_thread::sleep_until(next);
    }
  }
  std::sort(out.rtt_us.begin(), out.rtt_us.end());
  return out;
}

void print_round_trips(const PingOptions& p, const RoundTrips& r) {
  const std::vector<double>& rtt_us = r.rtt_us;
  std::printf("amsys-latency ping: %s -> %s, rate %s, cores %d/%d\n", p.ping_dds.c_str(),
              p.pong_dds.c_str(),
              p.rate > 0 ? (std::to_string(static_cast<long>(p.rate)) + " Hz").c_str() : "flat-out",
              p.ping_cpu, p.pong_cpu);
  std::printf(
      "samples %zu  lost %ld  round trip [us]: min %.1f  p50 %.1f  p90 %.1f  p99 %.1f  "
      "p99.9 %.1f  max %.1f\n",
      rtt_us.size(), r.lost, rtt_us.empty() ? NAN : rtt_us.front(), percentile(rtt_us, 50),
      percentile(rtt_us, 90), percentile(rtt_us, 99), percentile(rtt_us, 99.9),
      rtt_us.empty() ? NAN : rtt_us.back());
}

void write_round_trips_json(const PingOptions& p, const RoundTrips& r) {
  const std::vector<double>& rtt_us = r.rtt_us;
  nlohmann::json j{{"ping_dds", p.ping_dds},   {"pong_dds", p.pong_dds}, {"rate_hz", p.rate},
                   {"samples", rtt_us.size()}, {"lost", r.lost},         {"warmup", p.warmup},
                   {"ping_cpu", p.ping_cpu},   {"pong_cpu", p.pong_cpu}};
  j["rtt_us"] = {{"min", rtt_us.empty() ? NAN : rtt_us.front()},
                 {"max", rtt_us.empty() ? NAN : rtt_us.back()}};
  const double pct[] = {50, 90, 99, 99.9};
  for (double q : pct)
    j["rtt_us"]["p" + std::to_string(q).substr(0, q < 99.5 ? 2 : 4)] = percentile(rtt_us, q);
  std::ofstream out(p.json_file);
  if (!out) throw std::runtime_error("cannot write " + p.json_file);
  out << j.dump(2) << "\n";
}

int run_ping(const util::CommonOptions& o, const PingOptions& p, const char* self) {
  check_ping_options(p);
  const pid_t child = start_pong(o, p, self);
  util::pin_to_cpu(p.ping_cpu);
  if (p.realtime && !util::try_realtime_priority(80)) {
    std::fprintf(stderr, "amsys-latency: SCHED_FIFO not permitted; running without it\n");
  }
  hold_no_idle(p.no_idle);
  ParticipantConfig config =
      make_participant_config(p.ping_dds, o.domain, "", "amsys-latency-ping");
  config.security = security_config(o.security, o.security_identity, "operator");
  auto participant = Participant::create(config);
  auto writer = participant->writer<msg::LatencyPing>(TopicId::latency_ping);
  PongMailbox pongs;
  auto reader = participant->reader<msg::LatencyPong>(
      TopicId::latency_pong, {.on_data = [&](const msg::LatencyPong& pong) { pongs.put(pong); }});
  if (!writer->wait_for_match(10s) || !reader->wait_for_match(10s)) {
    stop_pong(*writer, child);
    throw std::runtime_error("pong process did not match within 10 s");
  }
  const RoundTrips r = measure_round_trips(*writer, pongs, p);
  stop_pong(*writer, child);
  print_round_trips(p, r);
  if (!p.json_file.empty()) write_round_trips_json(p, r);
  return r.rtt_us.empty() ? kExitFailure : kExitOk;
}

// This executable's path (the services are next to it).
std::string fs_self() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
  return std::string(buf, static_cast<std::size_t>(n));
}

struct WakeupOptions {
  double period_us = 1000.0;
  long count = 10000;
  int cpu = 0;
  int rt_priority = 0;
  std::string json_file;
};

// A thread pinned to one core sleeps to absolute deadlines one period apart (as the plant's
// realtime loop does) and records how late each wake-up is.
int run_wakeup(const WakeupOptions& w) {
  if (!(w.period_us >= 50.0 && w.period_us <= 1e6)) {
    throw UsageError("--period-us: 50 to 1000000, got " + std::to_string(w.period_us));
  }
  if (w.count < 1 || w.count > 10'000'000) throw UsageError("--count: 1 to 10000000");
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (w.cpu < 0 || (cores > 0 && w.cpu >= cores)) {
    throw UsageError("--cpu " + std::to_string(w.cpu) + ": this machine has cores 0.." +
                     std::to_string(cores - 1));
  }
  util::pin_to_cpu(w.cpu);
  bool fifo = false;
  if (w.rt_priority > 0) {
    fifo = util::try_realtime_priority(w.rt_priority);
    if (!fifo) {
      spdlog::warn("--rt-priority {}: SCHED_FIFO not permitted here; normal scheduling",
                   w.rt_priority);
    }
  }
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(w.period_us * 1e3));
  std::vector<double> late_us;
  late_us.reserve(static_cast<std::size_t>(w.count));
  long over_one = 0, over_two = 0;
  auto next = std::chrono::steady_clock::now();
  for (long i = 0; i < w.count && !util::shutdown_requested(); ++i) {
    next += period;
    std::this_thread::sleep_until(next);
    const auto late = std::chrono::steady_clock::now() - next;
    const double us = std::chrono::duration<double, std::micro>(late).count();
    late_us.push_back(us);
    over_one += us > w.period_us ? 1 : 0;
    over_two += us > 2 * w.period_us ? 1 : 0;
  }
  std::sort(late_us.begin(), late_us.end());
  std::printf("amsys-latency wakeup: period %.0f us, core %d, %s\n", w.period_us, w.cpu,
              fifo ? ("SCHED_FIFO " + std::to_string(w.rt_priority)).c_str() : "normal scheduling");
  std::printf(
      "wake-ups %zu  late [us]: p50 %.1f  p90 %.1f  p99 %.1f  p99.9 %.1f  max %.1f  "
      "later than 1 period: %ld (%.3f %%), later than 2 periods: %ld (%.3f %%)\n",
      late_us.size(), percentile(late_us, 50), percentile(late_us, 90), percentile(late_us, 99),
      percentile(late_us, 99.9), late_us.empty() ? NAN : late_us.back(), over_one,
      late_us.empty() ? 0.0 : 100.0 * static_cast<double>(over_one) / late_us.size(), over_two,
      late_us.empty() ? 0.0 : 100.0 * static_cast<double>(over_two) / late_us.size());
  if (!w.json_file.empty()) {
    nlohmann::json j{{"period_us", w.period_us},
                     {"cpu", w.cpu},
                     {"sched_fifo", fifo},
                     {"rt_priority", fifo ? w.rt_priority : 0},
                     {"wakeups", late_us.size()},
                     {"later_than_1_period", over_one},
                     {"later_than_2_periods", over_two}};
    j["late_us"] = {{"p50", percentile(late_us, 50)},
                    {"p90", percentile(late_us, 90)},
                    {"p99", percentile(late_us, 99)},
                    {"p99.9", percentile(late_us, 99.9)},
                    {"max", late_us.empty() ? NAN : late_us.back()}};
    std::ofstream out(w.json_file);
    if (!out) throw std::runtime_error("cannot write " + w.json_file);
    out << j.dump(2) << "\n";
  }
  return late_us.empty() ? kExitFailure : kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "DDS round-trip latency between two pinned processes (ping), the five services' loop "
      "latency (loop), and the machine's timer wake-up lateness (wakeup).",
      "amsys-latency"};
  app.require_subcommand(1);
  app.fallthrough();
  util::CommonOptions options;
  app.add_option("--domain", options.domain, "DDS domain id, 0-232")->capture_default_str();
  util::add_log_option(app, options);
  app.add_option("--security", options.security,
                 "DDS Security on both sides (ping), or on every service (loop): the keystore "
                 "folder made by amsys-security (docs/security.md); default: no security");
  app.add_option("--security-identity", options.security_identity,
                 "with --security, ping: the identity of both sides (default: operator)");

  PingOptions p;
  auto* ping =
      app.add_subcommand("ping", "ping-pong round trips; prints min/p50/p90/p99/p99.9/max");
  ping->add_option("--ping-dds", p.ping_dds, "vendor of the ping side: fastdds or cyclonedds")
      ->capture_default_str();
  ping->add_option("--pong-dds", p.pong_dds, "vendor of the pong side: fastdds or cyclonedds")
      ->capture_default_str();
  ping->add_option("--rate", p.rate, "pings per second; 0: flat-out (next ping on each pong)")
      ->capture_default_str();
  ping->add_option("--count", p.count, "measured round trips (warm-up excluded)")
      ->capture_default_str();
  ping->add_option("--warmup", p.warmup, "round trips discarded first")->capture_default_str();
  ping->add_option("--ping-cpu", p.ping_cpu, "core of the ping process")->capture_default_str();
  ping->add_option("--pong-cpu", p.pong_cpu, "core of the pong process")->capture_default_str();
  ping->add_option("--json", p.json_file, "also write the figures as JSON to FILE");
  ping->add_flag("--realtime", p.realtime, "try SCHED_FIFO priority 80 on both sides");
  ping->add_flag("--no-idle", p.no_idle,
                 "hold /dev/cpu_dma_latency at 0 on both sides (as the services' --no-idle)");

  int pong_cpu = 1;
  bool pong_rt = false;
  bool pong_no_idle = false;
  auto* pong = app.add_subcommand("pong", "the answering side (started by ping)");
  pong->add_option("--dds", options.dds, "vendor: fastdds or cyclonedds");
  pong->add_option("--cpu", pong_cpu, "core")->capture_default_str();
  pong->add_flag("--realtime", pong_rt, "try SCHED_FIFO");
  pong->add_flag("--no-idle", pong_no_idle, "hold /dev/cpu_dma_latency at 0");
  pong->group("");  // internal: not listed in --help

  WakeupOptions wk;
  auto* wakeup = app.add_subcommand(
      "wakeup",
      "how late a periodic thread pinned to one core wakes up (no DDS): the machine's floor "
      "under missed deadlines; prints p50/p90/p99/p99.9/max and the wake-ups later than one "
      "and two periods");
  wakeup->add_option("--period-us", wk.period_us, "period [us], 50-1000000")->capture_default_str();
  wakeup->add_option("--count", wk.count, "wake-ups measured")->capture_default_str();
  wakeup->add_option("--cpu", wk.cpu, "core of the thread")->capture_default_str();
  wakeup
      ->add_option("--rt-priority", wk.rt_priority,
                   "SCHED_FIFO priority 1-99 (refused: a warning, normal scheduling); 0: normal")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  wakeup->add_option("--json", wk.json_file, "also write the figures as JSON to FILE");

  latency::LoopOptions lo;
  auto* loop = app.add_subcommand(
      "loop",
      "the five services' realtime loop alone (no scenario) on the vendors and cores of a "
      "deployment; prints the plant's loop latency per hop and the periods without a fresh "
      "command, as in a run's metrics.json");
  latency::add_loop_options(*loop, lo);

  return util::run_main(app, argc, argv, options, [&]() -> int {
    util::install_shutdown_handlers();
    if (*wakeup) return run_wakeup(wk);
    if (*loop) {
      // Each service runs with its own identity from the keystore (deploy/security/policy.yaml).
      if (!options.security_identity.empty()) {
        throw UsageError("--security-identity: not with loop (each service uses its own identity)");
      }
      lo.security = options.security;
      return latency::run_loop(lo, options.domain, fs_self());
    }
    make_participant_config("", options.domain, "", "amsys-latency");
    if (*pong) return run_pong(options, pong_cpu, pong_rt, pong_no_idle);
    return run_ping(options, p, argv[0]);
  });
}
