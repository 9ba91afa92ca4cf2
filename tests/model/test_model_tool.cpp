// amsys-model as a program: JSON answers, exit codes and one-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "amsys/model/dynamics.hpp"

using namespace amsys::model;

namespace {

struct ToolRun {
  int exit_code = -1;
  std::string out;
};

ToolRun run(const std::string& args) {
  const std::string cmd = std::string(AMSYS_MODEL_EXE) + " " + args + " 2>&1";
  ToolRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

template <int R, int C>
Eigen::Matrix<double, R, C> matrix_from(const nlohmann::json& j) {
  Eigen::Matrix<double, R, C> m;
  for (int i = 0; i < R; ++i) {
    for (int k = 0; k < C; ++k)
      m(i, k) = j.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(k));
  }
  return m;
}

template <int N>
Eigen::Matrix<double, N, 1> vector_from(const nlohmann::json& j) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = j.at(static_cast<std::size_t>(i));
  return v;
}

}  // namespace

TEST(ModelTool, EvalPrintsTheLibraryTermsForAnyState) {
  const ToolRun r = run("eval --vehicle " AMSYS_VEHICLE_YAML
                        " --q 0.1,0.2,1,0.3,0.2,-0.1,0.4,-0.3 --qd 0.1,-0.2,0.3,0.5,-0.4,0.6,1,-2"
                        " --u 3,2.5,3.2,2.8,0.2,-0.1 --payload --compact");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  Vec8 q, qd;
  q << 0.1, 0.2, 1, 0.3, 0.2, -0.1, 0.4, -0.3;
  qd << 0.1, -0.2, 0.3, 0.5, -0.4, 0.6, 1, -2;
  Vec6 u;
  u << 3, 2.5, 3.2, 2.8, 0.2, -0.1;
  const VehicleParams& p = default_vehicle_params();
  DynamicsTerms t;
  evaluate_dynamics(p, q, qd, true, {}, t);
  EXPECT_LT((matrix_from<8, 8>(j["M"]) - t.M).norm(), 1e-15);
  EXPECT_LT((matrix_from<8, 8>(j["C"]) - t.C).norm(), 1e-15);
  EXPECT_LT((vector_from<8>(j["G"]) - t.G).norm(), 1e-15);
  EXPECT_LT((matrix_from<8, 6>(j["B"]) - t.B).norm(), 1e-15);
  EXPECT_LT((vector_from<8>(j["qdd"]) - forward_dynamics(p, q, qd, u, true)).norm(), 1e-12);
  const Pose pose = end_effector_pose(p, q);
  EXPECT_LT((vector_from<3>(j["end_effector"]["position"]) - pose.position).norm(), 1e-15);
  EXPECT_LT((matrix_from<3, 3>(j["end_effector"]["rotation"]) - pose.rotation).norm(), 1e-15);
  EXPECT_EQ(j["payload"], true);
  EXPECT_DOUBLE_EQ(j["parameters"]["body"]["mass"].get<double>(), 1.055);
  EXPECT_EQ(j["parameters"]["source"], AMSYS_VEHICLE_YAML);
}

TEST(ModelTool, HoverPrintsQuarterWeightPerRotor) {
  for (const bool payload : {false, true}) {
    const ToolRun r = run(std::string("hover --compact --vehicle " AMSYS_VEHICLE_YAML) +
                          (payload ? " --payload" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const double per_rotor = payload ? 3.310875 : 2.943;
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(j["u"][k].get<double>(), per_rotor, 1e-12);
    EXPECT_NEAR(j["u"][4].get<double>(), 0.0, 1e-12);
    EXPECT_NEAR(j["total_mass"].get<double>(), payload ? 1.35 : 1.2, 1e-12);
  }
}

TEST(ModelTool, BadArgumentsExitTwoWithOneLine) {
  // --config means the controller profiles file elsewhere; the vehicle file is --vehicle.
  for (const std::string args :
       {"eval --q 1,2,3", "eval --q 1,2,3,4,5,6,7,x", "eval --q 1,2,3,4,5,6,7,8 --u 1,2",
        "eval --q 1,2,3,4,5,6,7,8,", "eval --q 1,2,3,4,5,6,7,nan",
        "eval --q 1,2,3,4,5,6,7,8 --vehicle /nonexistent.yaml",
        "eval --q 1,2,3,4,5,6,7,8 --config " AMSYS_VEHICLE_YAML, "", "frobnicate"}) {
    const ToolRun r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << args << ": " << r.out;
    EXPECT_EQ(r.out.rfind("amsys-model: error: ", 0), 0u) << args << ": " << r.out;
  }
  EXPECT_NE(run("eval --q 1,2,3").out.find("--q: expected 8 comma-separated numbers, got 3"),
            std::string::npos);
}

TEST(ModelTool, HelpExitsZero) {
  const ToolRun r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("eval"), std::string::npos);
  EXPECT_NE(r.out.find("hover"), std::string::npos);
  EXPECT_NE(r.out.find("--vehicle"), std::string::npos);
}
