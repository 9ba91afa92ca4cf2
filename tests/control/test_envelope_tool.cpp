// amsys-envelope as a program: a CI-sized sweep writes envelope.json with every point and the
// boundary, and envelope.png; bad flags are refused with the flag named.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

struct Result {
  int status = -1;
  std::string output;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(AMSYS_ENVELOPE) + " " + args + " 2>&1";
  Result r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) r.output += buf.data();
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace

TEST(EnvelopeTool, SmallSweepWritesEveryPointTheBoundaryAndThePlot) {
  const fs::path out = fs::temp_directory_path() / ("amsys_envelope_" + std::to_string(getpid()));
  fs::remove_all(out);
  const Result r = run("--out " + out.string() +
                       " --losses 0,0.3 --actuators rotor2,joint2 --onsets 10 --seeds 1,2"
                       " --plant-vehicles nominal," +
                       kRoot + "/deploy/config/vehicles/worn-rotors.yaml");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream f(out / "envelope.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["points"].size(),
            2u * 2 * 1 * 2 * 2);  // losses x actuators x onsets x seeds x vehicles
  for (const auto& p : j["points"]) {
    EXPECT_TRUE(p.contains("holds"));
    EXPECT_TRUE(p["actuator"] == "rotor2" || p["actuator"] == "joint2");
  }
  for (const char* name : {"rotor1", "rotor4", "joint1", "joint2"}) {
    const auto& b = j["boundary"][name];
    EXPECT_GT(b["physical_limits"]["payload"].get<double>(),
              b["controller_limits"]["payload"].get<double>() - 1e-9)
        << name;  // 8 N allow at least what 6 N do
  }
  EXPECT_TRUE(j["breaks_at"].contains("rotor2"));
  EXPECT_GT(fs::file_size(out / "envelope.png"), 10000u);
  EXPECT_NE(r.output.find("rotor2"), std::string::npos) << r.output;
  fs::remove_all(out);
}

TEST(EnvelopeTool, BadFlagsAreRefusedWithTheFlagNamed) {
  Result r = run("--out /tmp/amsys_envelope_bad --losses 0,1.5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--losses"), std::string::npos) << r.output;
  r = run("--out /tmp/amsys_envelope_bad --actuators rotor9");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("rotor9"), std::string::npos) << r.output;
  r = run("--losses 0.1");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
}
