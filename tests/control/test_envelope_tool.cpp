// amsys-envelope as a program: a CI-sized sweep writes envelope.json with every point and the
// boundary, and envelope.png; bad flags are refused with the flag named.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../transport/process.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kRoot = AMSYS_SOURCE_DIR;

amsys::test::CommandResult run(const std::string& args) {
  return amsys::test::run(std::string(AMSYS_ENVELOPE) + " " + args);
}

}  // namespace

TEST(EnvelopeTool, SmallSweepWritesEveryPointTheBoundaryAndThePlot) {
  const fs::path out = fs::temp_directory_path() / ("amsys_envelope_" + std::to_string(getpid()));
  fs::remove_all(out);
  const auto r = run("--out " + out.string() +
                     " --losses 0,0.3 --actuators rotor2,joint2 --onsets 10 --seeds 1,2"
                     " --plant-vehicles nominal," +
                     kRoot + "/deploy/config/vehicles/worn-rotors.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.out;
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
  EXPECT_NE(r.out.find("rotor2"), std::string::npos) << r.out;
  fs::remove_all(out);
}

// --compare-degrade (docs/control.md §9.5): every point with the degradation on and off; 50 % on
// rotor 1 at hover diverges with heading kept and holds up with heading given up.
TEST(EnvelopeTool, CompareDegradeRunsEveryPointWithTheDegradationOnAndOff) {
  const fs::path out =
      fs::temp_directory_path() / ("amsys_envelope_cmp_" + std::to_string(getpid()));
  fs::remove_all(out);
  const auto r = run("--out " + out.string() +
                     " --losses 0.5 --actuators rotor1 --onsets 10 --seeds 1 --plant-vehicles "
                     "nominal --compare-degrade --no-plot");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream f(out / "envelope.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["points"].size(), 2u);
  int on = 0, off = 0;
  for (const auto& p : j["points"]) {
    if (p["give_up_heading"].get<bool>()) {
      ++on;
      EXPECT_FALSE(p["diverged"].get<bool>());
    } else {
      ++off;
      EXPECT_TRUE(p["diverged"].get<bool>());
    }
  }
  EXPECT_EQ(on, 1);
  EXPECT_EQ(off, 1);
  EXPECT_TRUE(j["by_degradation"]["on"]["diverges_from"]["rotor1"].is_null());
  EXPECT_DOUBLE_EQ(j["by_degradation"]["off"]["diverges_from"]["rotor1"].get<double>(), 0.5);
  EXPECT_NE(r.out.find("degradation off"), std::string::npos) << r.out;
  fs::remove_all(out);
}

TEST(EnvelopeTool, BadFlagsAreRefusedWithTheFlagNamed) {
  auto r = run("--out /tmp/amsys_envelope_bad --losses 0,1.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--losses"), std::string::npos) << r.out;
  r = run("--out /tmp/amsys_envelope_bad --actuators rotor9");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("rotor9"), std::string::npos) << r.out;
  r = run("--losses 0.1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
}
