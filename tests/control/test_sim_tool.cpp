// amsys-sim as a program: determinism of its files, and refusal of bad input with the key named.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;
const std::string kSim = AMSYS_SIM_BINARY;

// Under AddressSanitizer the 70 s paper scenario takes minutes; the 20 s hover one shows the same.
#if defined(__SANITIZE_ADDRESS__)
const std::string kDeterminismScenario = "hover.yaml";
#else
const std::string kDeterminismScenario = "paper.yaml";
#endif

struct Result {
  int status = -1;
  std::string output;  // stdout + stderr
};

Result run(const std::string& args) {
  const std::string cmd = kSim + " " + args + " 2>&1";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) r.output += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("amsys_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const char* kGroups[] = {"truth.csv",   "measurement.csv", "estimate.csv", "reference.csv",
                         "command.csv", "dob.csv",         "faults.csv",   "constraints.csv"};

}  // namespace

TEST(SimTool, TwoRunsWithOneSeedWriteIdenticalFiles) {
  const fs::path d = temp_dir("det");
  const std::string common =
      "--scenario " + kRoot + "/deploy/scenarios/paper.yaml --quiet --seed 7";
  const Result a = run(common + " --out " + (d / "a").string());
  const Result b = run(common + " --out " + (d / "b").string());
  const Result c = run(common.substr(0, common.size() - 1) + "8 --out " + (d / "c").string());
  ASSERT_EQ(a.status, 0) << a.output;
  ASSERT_EQ(b.status, 0) << b.output;
  ASSERT_EQ(c.status, 0) << c.output;
  for (const char* g : kGroups) {
    const std::string fa = slurp(d / "a" / g), fb = slurp(d / "b" / g);
    EXPECT_GT(fa.size(), 1000u) << g;
    EXPECT_TRUE(fa == fb) << g << " differs between two runs with seed 7";
  }
  // Another seed gives other noise: the files are not identical by accident.
  EXPECT_FALSE(slurp(d / "a" / "measurement.csv") == slurp(d / "c" / "measurement.csv"));
  EXPECT_TRUE(fs::exists(d / "a" / "metrics.json"));
  fs::remove_all(d);
}

TEST(SimTool, BadScenarioIsRefusedWithTheKeyNamed) {
  const fs::path d = temp_dir("bad");
  std::ofstream(d / "bad.yaml")
      << "name: bad\nduration_s: 10\ninitial_zeta: [0, 0, 1, 0, 0, 0]\n"
         "events:\n  - {at_s: 2, type: fault, actuator: rotor9, loss: 0.2}\n";
  const Result r = run("--scenario " + (d / "bad.yaml").string() + " --out " + (d / "o").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("key 'events[0].actuator'"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  fs::remove_all(d);
}

TEST(SimTool, UnknownProfileAndMissingFlagsAreUsageErrors) {
  const fs::path d = temp_dir("usage");
  const Result p =
      run("--scenario " + kRoot + "/deploy/scenarios/hover.yaml --profile nonesuch --out " +
          (d / "o").string());
  EXPECT_EQ(p.status, 2) << p.output;
  EXPECT_NE(p.output.find("nonesuch"), std::string::npos) << p.output;
  const Result m = run("--out " + (d / "o").string());
  EXPECT_EQ(m.status, 2) << m.output;
  EXPECT_NE(m.output.find("--scenario"), std::string::npos) << m.output;
  const Result h = run("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.output.find("--no-faults"), std::string::npos);
  fs::remove_all(d);
}
