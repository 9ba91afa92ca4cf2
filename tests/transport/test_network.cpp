// Network reach (docs/architecture.md, "Network reach"): loopback only by default, a named
// interface when asked. Uses network namespaces and veth pairs made here; needs root (skipped
// otherwise).
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "process.hpp"

using namespace std::chrono_literals;
using amsys::test::bin;
using amsys::test::Child;
using amsys::test::run;

namespace {

const char* kVendors[] = {"fastdds", "cyclonedds"};

std::string host_of(const std::string& address) {
  const auto colon = address.rfind(':');
  std::string host = address.substr(0, colon);
  const auto pct = host.find('%');
  if (pct != std::string::npos) host = host.substr(0, pct);
  return host;
}

bool loopback_or_wildcard(const std::string& host) {
  return host.rfind("127.", 0) == 0 || host == "0.0.0.0" || host == "*" || host == "[::1]" ||
         host == "[::]";
}

class Namespaces {
 public:
  Namespaces() : tag_("amsys" + std::to_string(getpid())) {}
  ~Namespaces() {
    for (const auto& ns : created_) run("ip netns del " + ns);
  }
  // A namespace with loopback up and IPv6 off (so the kernel sends nothing on its own).
  std::string make(const std::string& suffix) {
    const std::string ns = tag_ + suffix;
    if (run("ip netns add " + ns).exit_code != 0) return "";
    created_.push_back(ns);
    run("ip netns exec " + ns + " ip link set lo up");
    run("ip netns exec " + ns + " sysctl -qw net.ipv6.conf.all.disable_ipv6=1");
    run("ip netns exec " + ns + " sysctl -qw net.ipv6.conf.default.disable_ipv6=1");
    return ns;
  }
  const std::string& tag() const { return tag_; }

 private:
  std::string tag_;
  std::vector<std::string> created_;
};

long counter(const std::string& ns, const std::string& itf, const std::string& which) {
  const auto r = run("ip netns exec " + ns + " cat /sys/class/net/" + itf + "/statistics/" + which);
  return std::atol(r.out.c_str());
}

TEST(NetworkReach, DefaultSocketsAreLoopbackOnly) {
  for (const char* vendor : kVendors) {
    const std::string domain = vendor == std::string("fastdds") ? "195" : "196";
    Child pub({bin("amsys-topic"), "pub", "measurement", "{}", "--rate", "200", "--count", "0",
               "--wait", "0", "--dds", vendor, "--domain", domain});
    Child echo(
        {bin("amsys-topic"), "echo", "measurement", "--json", "--dds", vendor, "--domain", domain});
    std::this_thread::sleep_for(2s);
    for (pid_t pid : {pub.pid(), echo.pid()}) {
      const auto sockets = amsys::test::udp_sockets_of(pid);
      EXPECT_FALSE(sockets.empty()) << vendor << ": no UDP socket seen for pid " << pid;
      for (const auto& [local, peer] : sockets) {
        EXPECT_TRUE(loopback_or_wildcard(host_of(local))) << vendor << " bound to " << local;
        EXPECT_TRUE(loopback_or_wildcard(host_of(peer))) << vendor << " connected to " << peer;
      }
    }
  }
}

TEST(NetworkReach, NoPacketLeavesOnTheOtherInterfaceByDefault) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root for network namespaces";
  Namespaces spaces;
  const std::string host = spaces.make("h");
  const std::string peer = spaces.make("p");
  ASSERT_FALSE(host.empty() || peer.empty()) << "ip netns add failed";
  // The host has loopback and an uplink with an address, like a robot's computer with a NIC.
  ASSERT_EQ(
      run("ip link add up0 netns " + host + " type veth peer name up1 netns " + peer).exit_code, 0);
  run("ip netns exec " + host + " ip addr add 169.254.78.1/24 dev up0");
  run("ip netns exec " + peer + " ip addr add 169.254.78.2/24 dev up1");
  run("ip netns exec " + host + " ip link set up0 up");
  run("ip netns exec " + peer + " ip link set up1 up");
  run("ip netns exec " + host + " ip route add 224.0.0.0/4 dev up0");
  std::this_thread::sleep_for(300ms);
  const long tx_before = counter(host, "up0", "tx_packets");
  const std::string exec = "ip netns exec " + host + " ";
  for (const char* vendor : kVendors) {
    const auto r =
        run(exec + "sh -c '" + bin("amsys-topic") +
            " echo health --json --count 1 --timeout 10 --dds " + vendor + " --domain 7 > /tmp/" +
            spaces.tag() + vendor + ".out & " + bin("amsys-topic") +
            " pub health \"{\\\"state\\\": 1}\" --count 3 --rate 5 --dds " + vendor +
            " --domain 7; wait'");
    EXPECT_EQ(r.exit_code, 0) << r.out;
    const auto got = run("cat /tmp/" + spaces.tag() + vendor + ".out");
    EXPECT_NE(got.out.find("\"state\":1"), std::string::npos) << vendor << ": " << got.out;
  }
  EXPECT_EQ(counter(host, "up0", "tx_packets") - tx_before, 0)
      << "packets left on the uplink with default settings";
}

class NamedInterface : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(NamedInterface, ServicesInTwoNamespacesTalkOverTheVeth) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root for network namespaces";
  const auto [wi, ri] = GetParam();
  Namespaces spaces;
  const std::string a = spaces.make("a");
  const std::string b = spaces.make("b");
  ASSERT_FALSE(a.empty() || b.empty()) << "ip netns add failed";
  ASSERT_EQ(run("ip link add va netns " + a + " type veth peer name vb netns " + b).exit_code, 0);
  run("ip netns exec " + a + " ip addr add 169.254.77.1/24 dev va");
  run("ip netns exec " + b + " ip addr add 169.254.77.2/24 dev vb");
  for (const auto& [ns, itf] : {std::pair{a, std::string("va")}, std::pair{b, std::string("vb")}}) {
    run("ip netns exec " + ns + " ip link set " + itf + " up");
    run("ip netns exec " + ns + " ip route add 224.0.0.0/4 dev " + itf);
  }
  std::this_thread::sleep_for(300ms);
  const long rx_before = counter(a, "va", "rx_packets");
  const std::string out = ::testing::TempDir() + spaces.tag() + "veth.out";
  Child echo(
      {"ip", "netns", "exec", a, bin("amsys-topic"), "echo", "task_goal", "--json", "--count", "1",
       "--timeout", "15", "--dds", kVendors[ri], "--dds-interface", "va", "--domain", "9"},
      out);
  const auto pub = run("ip netns exec " + b + " " + bin("amsys-topic") +
                       " pub task_goal '{\"goal_id\": 42}' --wait 10 --dds " + kVendors[wi] +
                       " --dds-interface 169.254.77.2 --domain 9");
  EXPECT_EQ(pub.exit_code, 0) << pub.out;
  EXPECT_EQ(echo.wait(), 0) << "nothing received across the veth; the publisher said:\n" << pub.out;
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_NE(line.find("\"goal_id\":42"), std::string::npos) << line;
  EXPECT_GT(counter(a, "va", "rx_packets"), rx_before) << "traffic did not use the veth";
}

INSTANTIATE_TEST_SUITE_P(AllDirections, NamedInterface,
                         ::testing::Combine(::testing::Range(0, 2), ::testing::Range(0, 2)),
                         [](const auto& info) {
                           return std::string(kVendors[std::get<0>(info.param)]) + "_to_" +
                                  kVendors[std::get<1>(info.param)];
                         });

TEST(BadInput, UnknownVendorDomainTopicAndConfigExitTwoWithOneLine) {
  const struct {
    std::string command;
    std::string says;
  } cases[] = {
      {bin("amsys-topic") + " list --dds opendds", "unknown DDS vendor 'opendds'"},
      {bin("amsys-topic") + " list --domain 233", "domain id 233 out of range"},
      {bin("amsys-topic") + " echo no_such_topic", "unknown topic 'no_such_topic'"},
      {bin("amsys-topic") + " pub health '{\"state\": '", "malformed JSON"},
      {bin("amsys-topic") + " pub health '{\"stat\": 1}'", "unknown field 'stat'"},
      {bin("amsys-latency") + " ping --ping-dds nope", "unknown DDS vendor 'nope'"},
      {"AMSYS_DDS=bogus " + bin("amsys-topic") + " list", "AMSYS_DDS: unknown DDS vendor"},
      {bin("amsys-topic") + " list --dds-interface nosuch0", "no such interface"},
      {bin("amsys-plant") + " --vehicle /nonexistent/vehicle.yaml", "cannot open file"},
      {"printf 'profiles: [1,\\n' > /tmp/amsys_bad_profile.yaml && " + bin("amsys-controller") +
           " --config /tmp/amsys_bad_profile.yaml",
       "invalid YAML"},
      {bin("amsys-plant") + " --domain 300", "domain id 300 out of range"},
      {bin("amsys-plant") + " --cpu 64", "--cpu 64: this machine has cores"},
      {bin("amsys-controller") + " --rt-priority 100", "--rt-priority"},
      {bin("amsys-latency") + " wakeup --cpu 64", "--cpu 64: this machine has cores"},
      {bin("amsys-latency") + " wakeup --period-us 10", "--period-us: 50 to 1000000"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.command);
    EXPECT_EQ(r.exit_code, 2) << c.command << "\n" << r.out;
    EXPECT_NE(r.out.find(c.says), std::string::npos) << c.command << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.command << "\n" << r.out;
  }
}

// The machine's timer floor: every wake-up measured, the figures ordered, the JSON written.
TEST(Wakeup, MeasuresEveryWakeUpAndWritesOrderedPercentiles) {
  const std::string json = ::testing::TempDir() + "wakeup.json";
  const auto r =
      run(bin("amsys-latency") + " wakeup --count 300 --period-us 500 --cpu 0 --json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("wake-ups 300"), std::string::npos) << r.out;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("wakeups").get<int>(), 300);
  const auto& l = j.at("late_us");
  EXPECT_GE(l.at("p50").get<double>(), 0.0);
  EXPECT_LE(l.at("p50").get<double>(), l.at("p99").get<double>());
  EXPECT_LE(l.at("p99").get<double>(), l.at("max").get<double>());
  EXPECT_LE(j.at("later_than_2_periods").get<int>(), j.at("later_than_1_period").get<int>());
}

}  // namespace
