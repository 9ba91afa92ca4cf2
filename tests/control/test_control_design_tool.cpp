// amsys-design as a program: JSON per axis for a profile, exit 2 with the key named otherwise.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct ToolRun {
  int status = -1;
  std::string out;
};

ToolRun run(const std::string& args) {
  ToolRun r;
  const std::string cmd = std::string(AMSYS_DESIGN_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

double re(const nlohmann::json& c) {
  return c.at(0).get<double>();
}

}  // namespace

TEST(DesignTool, PrintsEachAxisDesignAsJson) {
  const ToolRun r = run(std::string("--profile tuned --config ") + AMSYS_CONTROLLER_YAML);
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("profile"), "tuned");
  ASSERT_EQ(j.at("axes").size(), 8u);
  for (const auto& a : j.at("axes")) {
    for (const char* key : {"laguerre", "omega", "psi", "k_mpc", "k_lqr", "eigenvalues_nominal"}) {
      EXPECT_TRUE(a.contains(key)) << a.at("axis") << " " << key;
    }
    const int n = a.at("laguerre").at("terms").get<int>();
    EXPECT_EQ(a.at("omega").size(), static_cast<std::size_t>(n));
    EXPECT_EQ(a.at("psi").at(0).size(), 3u);
  }
  // The σ axes use p = α + 2β: K_mpc equals the LQR gain [60, 1200, 8000] (docs/control.md §2.6).
  const auto& theta = j.at("axes").at(4);
  EXPECT_EQ(theta.at("axis"), "theta");
  EXPECT_NEAR(theta.at("k_mpc").at(2).get<double>(), 8000.0, 1.0);
  for (const auto& e : theta.at("eigenvalues_nominal")) EXPECT_LT(re(e), -10.0);
  // Both cascades are stable for the default profile.
  for (const auto& e : j.at("cascades").at("x_theta")) EXPECT_LT(re(e), 0.0);
}

TEST(DesignTool, PaperCascadeIsUnstableAndPaperStableIsNot) {
  // docs/control.md §4: the literal Table 1 tuning oscillates in x/pitch with a ~2 s period.
  const nlohmann::json paper = nlohmann::json::parse(
      run(std::string("--profile paper --config ") + AMSYS_CONTROLLER_YAML).out);
  const auto& worst = paper.at("cascades").at("x_theta").at(0);
  EXPECT_GT(re(worst), 0.0);
  const double period = 2.0 * M_PI / std::abs(worst.at(1).get<double>());
  EXPECT_GT(period, 1.5);
  EXPECT_LT(period, 2.5);
  const nlohmann::json stable = nlohmann::json::parse(
      run(std::string("--profile paper-stable --config ") + AMSYS_CONTROLLER_YAML).out);
  for (const auto& e : stable.at("cascades").at("x_theta")) EXPECT_LT(re(e), 0.0);
}

TEST(DesignTool, UnknownProfileAndBadFileExitWithTwo) {
  const ToolRun r = run(std::string("--profile nope --config ") + AMSYS_CONTROLLER_YAML);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("key 'profiles.nope': no such profile"), std::string::npos) << r.out;
  EXPECT_EQ(run("--profile tuned --config /nonexistent.yaml").status, 2);
  EXPECT_EQ(run("--bogus").status, 2);
  EXPECT_EQ(run("--help").status, 0);
}
