// deploy/launch.sh on deployments whose "services" are stand-ins: amsys-topic publishing the
// health sample of each service (the supervisor's stand-in ends after a few seconds, as the
// supervisor does at the end of a scenario), and a script that ignores SIGTERM. Checks the
// launcher's own work: start with vendor and core, health wait, prefixed logs, recording, the
// end of the run, clean stop, Ctrl-C, SIGKILL after the grace time, exit codes.
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "../transport/process.hpp"

namespace fs = std::filesystem;
using namespace amsys;
using namespace std::chrono_literals;

namespace {

// Domains 228-231 belong to these tests (test_fault_cli 216-223, test_record 224-227).
constexpr int kDomainRun = 228;
constexpr int kDomainFailing = 229;
constexpr int kDomainSigint = 230;
constexpr int kDomainStubborn = 231;
constexpr int kDomainKeepGoing = 125;  // of the reliability tests' 116-130

std::string launcher() {
  return std::string(AMSYS_SOURCE_DIR) + "/deploy/launch.sh";
}
std::string hover() {
  return std::string(AMSYS_SOURCE_DIR) + "/deploy/scenarios/hover.yaml";
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A service played by amsys-topic publishing its health sample at 10 Hz (`count` 0: until
// stopped).
std::string health_service(const std::string& name, int id, const std::string& dds, int core,
                           int count, const std::string& json = "") {
  std::string s = "  - name: " + name + "\n    executable: amsys-topic\n    host: local\n";
  s += "    dds: " + dds + "\n";
  if (core >= 0) s += "    core: " + std::to_string(core) + "\n";
  const std::string body = json.empty() ? "{\"service_id\": " + std::to_string(id) + "}" : json;
  s += "    args: [pub, health, '" + body + "', --rate, \"10\", --count, \"" +
       std::to_string(count) + "\"]\n";
  return s;
}

std::string deployment(int domain, const std::string& services) {
  return "# launcher test\nname: stand-ins\ndomain: " + std::to_string(domain) +
         "\nends_with: supervisor\nrecorder:\n  dds: cyclonedds\nservices:\n" + services;
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// The real amsys-record and amsys-topic, and an amsys-report stand-in that notes its argument
// (the real one is tested on a recorded folder in test_record; matplotlib takes seconds here).
fs::path tools_dir() {
  static const fs::path dir = [] {
    const fs::path d = fresh_dir("launch_bin");
    for (const char* tool : {"amsys-record", "amsys-topic"}) {
      fs::create_symlink(fs::path(AMSYS_BIN_DIR) / tool, d / tool);
    }
    const fs::path report = write(d, "amsys-report",
                                  "#!/bin/sh\necho \"report of $1\" > \"$1/summary.md\"\n"
                                  "echo \"$1/summary.md\"\n");
    fs::permissions(report, fs::perms::owner_all);
    return d;
  }();
  return dir;
}

std::string launch(const fs::path& dep, const fs::path& out, const std::string& extra = "") {
  return launcher() + " --deployment " + dep.string() + " --scenario " + hover() + " --bin " +
         tools_dir().string() + " --out " + out.string() + " " + extra;
}

// The pids the launcher reports ("started plant (pid 123, ...").
std::vector<pid_t> started_pids(const std::string& output) {
  std::vector<pid_t> pids;
  const std::regex re(R"(started \S+ \(pid (\d+))");
  for (auto it = std::sregex_iterator(output.begin(), output.end(), re);
       it != std::sregex_iterator(); ++it) {
    pids.push_back(static_cast<pid_t>(std::stol((*it)[1])));
  }
  return pids;
}

bool alive(pid_t pid) {
  return ::kill(pid, 0) == 0 || errno != ESRCH;
}

std::string five(int supervisor_count) {
  return health_service("plant", 0, "cyclonedds", 0, 0) +
         health_service("estimator", 1, "fastdds", 0, 0) +
         health_service("planner", 2, "fastdds", -1, 0) +
         health_service("controller", 3, "cyclonedds", 1, 0) +
         health_service("supervisor", 4, "fastdds", 1, supervisor_count);
}

TEST(Launcher, RunsUntilTheSupervisorEndsThenStopsEverythingAndReports) {
  const fs::path d = fresh_dir("launch_run");
  const fs::path dep = write(d, "dep.yaml", deployment(kDomainRun, five(40)));
  const fs::path out = d / "run";
  const auto r = test::run(launch(dep, out));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("every service reported ok by the supervisor"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("supervisor ended: end of the run"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[record] amsys-record: recording"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[report] "), std::string::npos) << r.out;
  EXPECT_EQ(read_text(out / "summary.md"), "report of " + out.string() + "\n");
  // Each service with its vendor, domain, mode and core.
  const std::string plant_cmd = read_text(out / "logs/plant.cmd");
  EXPECT_NE(plant_cmd.find("taskset -c 0 "), std::string::npos) << plant_cmd;
  EXPECT_NE(plant_cmd.find("--dds cyclonedds --domain 228 --mode realtime"), std::string::npos)
      << plant_cmd;
  EXPECT_EQ(read_text(out / "logs/planner.cmd").find("taskset"), std::string::npos);
  EXPECT_NE(read_text(out / "logs/controller.cmd").find("taskset -c 1 "), std::string::npos);
  // The recorder saw every service's health.
  const std::string health = read_text(out / "amsys_health.csv");
  for (int id = 0; id < 5; ++id) {
    EXPECT_NE(health.find("\n" + std::to_string(id) + ","), std::string::npos) << id;
  }
  const auto pids = started_pids(r.out);
  ASSERT_EQ(pids.size(), 5u) << r.out;
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "pid " << p << " still running";
}

TEST(Launcher, AServiceThatFailsFailsTheRun) {
  const fs::path d = fresh_dir("launch_fail");
  // The plant's stand-in exits 2 at once (not a health sample).
  const std::string services = health_service("plant", 0, "fastdds", -1, 0, "{\"nope\": 1}") +
                               health_service("supervisor", 4, "fastdds", -1, 0);
  const fs::path dep = write(d, "dep.yaml", deployment(kDomainFailing, services));
  const auto start = std::chrono::steady_clock::now();
  const auto r = test::run(launch(dep, d / "run", "--no-report"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("plant failed (exit status 2)"), std::string::npos) << r.out;
  EXPECT_LT(std::chrono::steady_clock::now() - start, 15s) << "the launcher should stop at once";
  for (pid_t p : started_pids(r.out)) EXPECT_FALSE(alive(p)) << "pid " << p;
}

// --keep-going (tools/campaign/campaign.py kills services on purpose): a service that fails is
// named, the run goes on until the supervisor ends it, and the exit status still says one failed.
TEST(Launcher, KeepGoingRunsOnPastAFailedServiceAndStillSaysSo) {
  const fs::path d = fresh_dir("launch_keep_going");
  const std::string services = health_service("plant", 0, "fastdds", -1, 0, "{\"nope\": 1}") +
                               health_service("supervisor", 4, "fastdds", -1, 30);
  const fs::path dep = write(d, "dep.yaml", deployment(kDomainKeepGoing, services));
  const auto start = std::chrono::steady_clock::now();
  const auto r = test::run(launch(dep, d / "run", "--no-report --keep-going --health-timeout 0"));
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("plant failed (exit status 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("supervisor ended: end of the run"), std::string::npos) << r.out;
  EXPECT_GT(took, 2s) << "the run ended with the failed plant, not with the supervisor";
  for (pid_t p : started_pids(r.out)) EXPECT_FALSE(alive(p)) << "pid " << p;
}

// Hosts in namespaces and over ssh: tests/deploy (label deploy).
TEST(Launcher, RefusesAnUnknownHostKindAndUnknownKeysBeforeStartingAnything) {
  const fs::path d = fresh_dir("launch_refuse");
  std::string remote = health_service("supervisor", 4, "fastdds", -1, 0);
  remote.replace(remote.find("host: local"), 11, "host: robot1");
  const fs::path dep = write(d, "dep.yaml", deployment(kDomainFailing, remote));
  const auto r = test::run(launch(dep, d / "run"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("service 'supervisor': key 'host': unknown host kind 'robot1'"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(d / "run")) << "nothing started, nothing written";

  const fs::path typo =
      write(d, "typo.yaml",
            deployment(kDomainFailing,
                       health_service("supervisor", 4, "fastdds", -1, 0) + "    cores: 1\n"));
  const auto t = test::run(launch(typo, d / "run"));
  EXPECT_EQ(t.exit_code, 2) << t.out;
  EXPECT_NE(t.out.find("unknown key 'cores'"), std::string::npos) << t.out;

  const auto bad_mode = test::run(launch(dep, d / "run", "--mode fast"));
  EXPECT_EQ(bad_mode.exit_code, 2) << bad_mode.out;
}

TEST(Launcher, CtrlCStopsEveryServiceAndTheRecorderKeepsWhatItGot) {
  const fs::path d = fresh_dir("launch_sigint");
  const fs::path dep = write(d, "dep.yaml", deployment(kDomainSigint, five(0)));
  const fs::path out = d / "run";
  const fs::path log = d / "launch.log";
  test::Child child({"bash", "-c", launch(dep, out, "--no-report")}, log.string());
  const auto until = std::chrono::steady_clock::now() + 40s;
  while (read_text(log).find("every service reported ok") == std::string::npos) {
    ASSERT_LT(std::chrono::steady_clock::now(), until) << read_text(log);
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(500ms);
  child.signal(SIGINT);
  EXPECT_EQ(child.wait(), 130) << read_text(log);
  const std::string text = read_text(log);
  EXPECT_NE(text.find("interrupted: stopping"), std::string::npos) << text;
  const auto pids = started_pids(text);
  ASSERT_EQ(pids.size(), 5u) << text;
  for (pid_t p : pids) EXPECT_FALSE(alive(p)) << "pid " << p;
  const std::string health = read_text(out / "amsys_health.csv");
  EXPECT_GT(std::count(health.begin(), health.end(), '\n'), 5) << health;
}

TEST(Launcher, AServiceThatIgnoresSigtermIsKilledAfterTheGraceTime) {
  const fs::path d = fresh_dir("launch_stubborn");
  const fs::path script = write(d, "stubborn.sh",
                                "#!/bin/bash\n[ \"$1\" = --help ] && exit 0\ntrap '' TERM\n"
                                "while :; do sleep 0.05; done\n");
  fs::permissions(script, fs::perms::owner_all);
  const std::string services = "  - name: estimator\n    executable: " + script.string() + "\n" +
                               health_service("supervisor", 4, "fastdds", -1, 20);
  const fs::path dep = write(d, "dep.yaml", deployment(kDomainStubborn, services));
  const auto r = test::run(launch(dep, d / "run", "--no-report --grace 1 --health-timeout 0"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("estimator did not stop within 1 s of SIGTERM: SIGKILL"), std::string::npos)
      << r.out;
  for (pid_t p : started_pids(r.out)) EXPECT_FALSE(alive(p)) << "pid " << p;
}

}  // namespace
