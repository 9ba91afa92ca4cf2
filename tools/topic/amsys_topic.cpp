// amsys-topic: list, echo, measure and publish the project's topics (like `ros2 topic`).
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

#include "amsys/transport/message_json.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/signals.hpp"
#include "amsys/util/system.hpp"

namespace {

using namespace amsys;
using namespace amsys::transport;

std::string qos_text(const Qos& q) {
  std::string s = q.reliability == Reliability::reliable ? "reliable" : "best-effort";
  s += q.history_depth > 0 ? ", keep-last " + std::to_string(q.history_depth) : ", keep-all";
  s += q.durability == Durability::transient_local ? ", transient-local" : ", volatile";
  if (q.deadline.count() > 0) {
    s += ", deadline " + std::to_string(q.deadline.count() / 1000000.0).substr(0, 5) + " ms";
  }
  return s;
}

TopicId topic_arg(const std::string& name) {
  const auto id = find_topic(name);
  if (!id) throw UsageError("unknown topic '" + name + "' (see amsys-topic list)");
  return *id;
}

// `identity`: the default DDS Security identity (pub writes as the operator; list, echo and hz
// read as the read-only observer).
std::unique_ptr<Participant> open(const util::CommonOptions& o, const std::string& lockstep,
                                  const std::string& identity = "observer") {
  ParticipantConfig config =
      make_participant_config(o.dds, o.domain, o.dds_interface, "amsys-topic", o.dds_peers);
  if (lockstep == "lockstep") config.mode = LoopMode::lockstep;
  config.security = security_config(o.security, o.security_identity, identity);
  return Participant::create(config);
}

int cmd_list(const util::CommonOptions& o, double wait_s) {
  auto participant = open(o, "realtime");
  std::this_thread::sleep_for(std::chrono::duration<double>(wait_s));
  const auto seen = participant->discovered();
  std::printf("%-26s %-18s %-8s %-8s %s\n", "TOPIC", "TYPE", "WRITERS", "READERS",
              "QOS (realtime)");
  for (const TopicSpec& t : all_topics()) {
    int writers = 0, readers = 0;
    for (const auto& e : seen) {
      if (e.topic != t.name) continue;
      (e.is_writer ? writers : readers) += 1;
    }
    const char* type =
        msg::visit_kind(t.kind, []<class T>() { return msg::MessageTraits<T>::name; });
    std::printf("%-26s %-18s %-8d %-8d %s; %s\n", std::string(t.name).c_str(), type, writers,
                readers, qos_text(t.qos).c_str(), std::string(t.rate).c_str());
  }
  return kExitOk;
}

int cmd_echo(const util::CommonOptions& o, TopicId id, long count, bool json, double timeout_s,
             const std::string& mode) {
  auto participant = open(o, mode);
  std::atomic<long> received{0};
  std::mutex out;
  return msg::visit_kind(topic_spec(id).kind, [&]<class T>() {
    auto reader = participant->reader<T>(id, {.on_data = [&](const T& m) {
                                           if (count > 0 && received.load() >= count) return;
                                           const nlohmann::json j = to_json(m);
                                           {
                                             std::lock_guard lock(out);
                                             std::cout << (json ? j.dump() : j.dump(2))
                                                       << (json ? "\n" : "\n---\n") << std::flush;
                                           }
                                           if (count > 0 && received.fetch_add(1) + 1 >= count)
                                             util::request_shutdown();
                                         }});
    util::wait_for_shutdown(timeout_s > 0 ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::duration<double>(timeout_s))
                                          : std::chrono::hours(24 * 365));
    reader.reset();
    if (count > 0 && received.load() < count) {
      std::fprintf(stderr, "amsys-topic: error: received %ld of %ld samples\n", received.load(),
                   count);
      return kExitFailure;
    }
    return kExitOk;
  });
}

int cmd_hz(const util::CommonOptions& o, TopicId id, double window_s, long count) {
  auto participant = open(o, "realtime");
  std::mutex m;
  std::vector<std::int64_t> stamps;
  return msg::visit_kind(topic_spec(id).kind, [&]<class T>() {
    auto reader = participant->reader<T>(id, {.on_data = [&](const T&) {
                                           std::lock_guard lock(m);
                                           stamps.push_back(util::monotonic_ns());
                                         }});
    long reports = 0;
    while (!util::wait_for_shutdown(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double>(window_s)))) {
      std::vector<std::int64_t> s;
      {
        std::lock_guard lock(m);
        s.swap(stamps);
      }
      if (s.size() < 2) {
        std::printf("no new samples in %.1f s\n", window_s);
      } else {
        std::int64_t lo = INT64_MAX, hi = 0;
        for (std::size_t i = 1; i < s.size(); ++i) {
          lo = std::min(lo, s[i] - s[i - 1]);
          hi = std::max(hi, s[i] - s[i - 1]);
        }
        const double rate = (s.size() - 1) / ((s.back() - s.front()) * 1e-9);
        std::printf("average rate: %.1f Hz  min: %.3f ms  max: %.3f ms  samples: %zu\n", rate,
                    lo * 1e-6, hi * 1e-6, s.size());
      }
      std::fflush(stdout);
      if (count > 0 && ++reports >= count) break;
    }
    return kExitOk;
  });
}

int cmd_pub(const util::CommonOptions& o, TopicId id, const std::string& text, double rate,
            long count, double wait_s, const std::string& mode) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(std::string("malformed JSON: ") + e.what());
  }
  return msg::visit_kind(topic_spec(id).kind, [&]<class T>() {
    T sample{};
    try {
      sample = from_json<T>(j);
    } catch (const MessageJsonError& e) {
      throw UsageError(std::string(msg::MessageTraits<T>::name) + ": " + e.what());
    }
    auto participant = open(o, mode, "operator");
    auto writer = participant->writer<T>(id);
    if (!writer->wait_for_match(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double>(wait_s)))) {
      std::fprintf(stderr, "amsys-topic: no reader matched within %.1f s; publishing anyway\n",
                   wait_s);
    }
    const auto period = rate > 0 ? std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::duration<double>(1.0 / rate))
                                 : std::chrono::nanoseconds(0);
    auto next = std::chrono::steady_clock::now();
    for (long i = 0; (count <= 0 || i < count) && !util::shutdown_requested(); ++i) {
      writer->write(sample);
      if (period.count() > 0) {
        next += period;
        std::this_thread::sleep_until(next);
      }
    }
    // Reliable samples reach their readers before the writer goes away: a reader the writer has
    // matched may not have matched the writer yet (its side of discovery is later), and only
    // acknowledges once it has the samples. A fixed sleep here lost samples across the veth.
    constexpr auto kAckTimeout = std::chrono::seconds(5);
    if (!writer->wait_for_acks(kAckTimeout)) {
      std::fprintf(stderr, "amsys-topic: not every reader acknowledged within %lld s\n",
                   static_cast<long long>(kAckTimeout.count()));
    }
    return kExitOk;
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"List, echo, measure and publish amsys topics over DDS.", "amsys-topic"};
  app.require_subcommand(1);
  app.fallthrough();
  util::CommonOptions options;
  util::add_common_options(app, options, "");
  std::string mode = "realtime";
  app.add_option("--mode", mode, "QoS of the control-path topics: realtime or lockstep")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();

  double list_wait = 1.5;
  auto* list = app.add_subcommand("list",
                                  "the project's topics with type and QoS, and how many "
                                  "writers and readers are seen on the domain now");
  list->add_option("--wait", list_wait, "seconds of discovery before listing")
      ->capture_default_str();

  std::string topic;
  long count = 0;
  bool json = false;
  double timeout = 0;
  auto* echo = app.add_subcommand("echo", "print each sample of TOPIC");
  echo->add_option("topic", topic, "topic name, e.g. measurement or amsys/measurement")->required();
  echo->add_option("--count", count, "stop after N samples (0: never)");
  echo->add_flag("--json", json, "one compact JSON object per line");
  echo->add_option("--timeout", timeout,
                   "give up after S seconds (0: never); exit 1 if --count "
                   "samples did not arrive");

  double window = 1.0;
  auto* hz = app.add_subcommand("hz", "rate and min/max interval of TOPIC");
  hz->add_option("topic", topic, "topic name")->required();
  hz->add_option("--window", window, "seconds per report")->capture_default_str();
  hz->add_option("--count", count, "stop after N reports (0: never)");

  std::string body;
  double rate = 0;
  long pub_count = 1;
  double wait = 2.0;
  auto* pub = app.add_subcommand(
      "pub",
      "publish JSON on TOPIC (fields not given are zero), then wait up to 5 s until reliable "
      "readers acknowledged every sample");
  pub->add_option("topic", topic, "topic name")->required();
  pub->add_option("json", body,
                  "sample as a JSON object, e.g. '{\"seq\": 1, \"q\": [0,0,1,0,0,0,0,0]}'")
      ->required();
  pub->add_option("--rate", rate, "samples per second (0: as fast as possible)");
  pub->add_option("--count", pub_count, "samples to publish (0: until Ctrl-C)")
      ->capture_default_str();
  pub->add_option("--wait", wait, "seconds to wait for a reader before publishing")
      ->capture_default_str();

  return util::run_main(app, argc, argv, options, [&]() -> int {
    util::install_shutdown_handlers();
    if (*list) return cmd_list(options, list_wait);
    // Validate everything before touching DDS.
    make_participant_config(options.dds, options.domain, options.dds_interface, "amsys-topic",
                            options.dds_peers);
    const TopicId id = topic_arg(topic);
    if (*echo) return cmd_echo(options, id, count, json, timeout, mode);
    if (*hz) return cmd_hz(options, id, window, count);
    return cmd_pub(options, id, body, rate, pub_count, wait, mode);
  });
}
