// amsys-model: inspect the vehicle model. `eval` prints M, C, G, B, q'' and the end-effector
// pose at a given state and input as JSON; `hover` prints the equilibrium inputs.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "amsys/model/dynamics.hpp"
#include "amsys/model/kinematics.hpp"
#include "amsys/model/params.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"

namespace {

using namespace amsys::model;
// Keys in the order written: state first, then the terms, then the parameters.
using json = nlohmann::ordered_json;

// "a,b,c" -> exactly n finite numbers, else a one-line UsageError naming the flag.
template <int N>
Eigen::Matrix<double, N, 1> parse_vector(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    const std::string trimmed =
        first == std::string::npos ? "" : item.substr(first, last - first + 1);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(trimmed.c_str(), &end);
    if (trimmed.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      throw amsys::UsageError(flag + ": '" + trimmed + "' is not a finite number");
    }
    values.push_back(v);
  }
  if (!text.empty() && text.back() == ',') {
    throw amsys::UsageError(flag + ": trailing comma");
  }
  if (static_cast<int>(values.size()) != N) {
    throw amsys::UsageError(flag + ": expected " + std::to_string(N) +
                            " comma-separated numbers, got " + std::to_string(values.size()));
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = values[static_cast<std::size_t>(i)];
  return out;
}

template <typename Derived>
json matrix_json(const Eigen::MatrixBase<Derived>& m) {
  json rows = json::array();
  for (int i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

template <typename Derived>
json vector_json(const Eigen::MatrixBase<Derived>& v) {
  json out = json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

json params_json(const VehicleParams& p) {
  json dh = json::array();
  for (const DhRow& r : p.dh) {
    dh.push_back({{"theta_offset", r.theta_offset}, {"d", r.d}, {"a", r.a}, {"alpha", r.alpha}});
  }
  return {{"source", p.source},
          {"gravity", p.g},
          {"body", {{"mass", p.body_mass}, {"inertia", matrix_json(p.body_inertia)}}},
          {"rotors",
           {{"arm_length", p.d},
            {"thrust_coefficient", p.kf},
            {"drag_coefficient", p.km},
            {"gamma", p.gamma},
            {"speed_max", p.rotor_speed_max}}},
          {"servos", {{"torque_constant", p.ktau}}},
          {"arm",
           {{"base_offset", p.d0},
            {"base_rotation", matrix_json(p.base_rotation)},
            {"dh", dh},
            {"link1",
             {{"mass", p.link1_mass}, {"com", p.lc1}, {"inertia", matrix_json(p.link1_inertia)}}},
            {"link2",
             {{"mass", p.link2_mass}, {"com", p.lc2}, {"inertia", matrix_json(p.link2_inertia)}}}}},
          {"u_min", vector_json(p.u_min)},
          {"u_max", vector_json(p.u_max)},
          {"payload", {{"mass", p.payload_mass}}},
          {"sensors",
           {{"noise_mean", vector_json(p.noise_mean)}, {"noise_std", vector_json(p.noise_std)}}},
          {"total_mass", total_mass(p, false)},
          {"total_mass_with_payload", total_mass(p, true)}};
}

std::string executable_path(const char* argv0) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : self.string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Inspect the quadrotor + arm model: dynamics terms at a state, hover inputs.",
               "amsys-model");
  app.require_subcommand(1);
  app.fallthrough();
  amsys::util::CommonOptions common;
  // --vehicle, as in every executable that reads the vehicle file (docs/architecture.md,
  // "Conventions"); --config names the controller profiles file elsewhere.
  std::string vehicle_file;
  app.add_option("--vehicle", vehicle_file,
                 "vehicle parameter file (default: deploy/config/vehicle.yaml beside the build, "
                 "else in the checkout it was built from, else relative to the working "
                 "directory)");
  amsys::util::add_log_option(app, common);

  CLI::App* eval = app.add_subcommand(
      "eval",
      "print M, C, C*qd, G, B, qdd = M^-1 (B u - C qd - G), the end-effector pose and the "
      "parameters as JSON (u is applied as given, without the plant's clipping)");
  std::string q_text, qd_text = "0,0,0,0,0,0,0,0", u_text = "0,0,0,0,0,0";
  bool payload = false;
  bool compact = false;
  app.add_flag("--compact", compact, "print the JSON on one line");
  eval->add_option("--q", q_text, "q = x,y,z,psi,theta,phi,theta1,theta2 (m, rad)")->required();
  eval->add_option("--qd", qd_text, "q_dot, 8 comma-separated numbers (default zeros)");
  eval->add_option("--u", u_text, "u = F1,F2,F3,F4,tau_m1,tau_m2 (N, N m; default zeros)");
  eval->add_flag("--payload", payload, "the payload is held");

  CLI::App* hover = app.add_subcommand(
      "hover", "print the equilibrium inputs with the body level and the arm hanging, as JSON");
  hover->add_flag("--payload", payload, "the payload is held");

  return amsys::util::run_main(app, argc, argv, common, [&]() {
    const std::string file =
        vehicle_file.empty() ? default_vehicle_file(executable_path(argv[0])) : vehicle_file;
    const VehicleParams params = load_vehicle_params(file);
    json out;
    if (*eval) {
      const Vec8 q = parse_vector<8>("--q", q_text);
      const Vec8 qd = parse_vector<8>("--qd", qd_text);
      const Vec6 u = parse_vector<6>("--u", u_text);
      DynamicsTerms t;
      evaluate_dynamics(params, q, qd, payload, ActuatorGains{}, t);
      const Vec8 qdd = forward_dynamics(params, q, qd, u, payload);
      const Pose pose = end_effector_pose(params, q);
      out = {{"q", vector_json(q)},
             {"qd", vector_json(qd)},
             {"u", vector_json(u)},
             {"payload", payload},
             {"M", matrix_json(t.M)},
             {"C", matrix_json(t.C)},
             {"Cqd", vector_json(t.Cqd)},
             {"G", vector_json(t.G)},
             {"B", matrix_json(t.B)},
             {"tau", vector_json(Vec8(t.B * u))},
             {"qdd", vector_json(qdd)},
             {"energy", energy(params, q, qd, payload)},
             {"end_effector",
              {{"position", vector_json(pose.position)},
               {"rotation", matrix_json(pose.rotation)},
               {"euler_zyx", vector_json(euler_zyx(pose.rotation))},
               {"jacobian", matrix_json(end_effector_jacobian(params, q))}}},
             {"parameters", params_json(params)}};
    } else {
      const Vec6 u = hover_inputs(params, payload);
      Vec8 q = Vec8::Zero();
      out = {{"payload", payload},
             {"q", vector_json(q)},
             {"total_mass", total_mass(params, payload)},
             {"u", vector_json(u)},
             {"rotor_speeds", rotor_speeds(params, u)},
             {"parameters", params_json(params)}};
    }
    std::cout << (compact ? out.dump() : out.dump(2)) << "\n";
    return amsys::kExitOk;
  });
}
