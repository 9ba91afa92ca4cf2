// amsys-design: prints the design a controller profile produces, as JSON: per axis the Laguerre
// parameters, Ω, Ψ, the unconstrained MPC gain, the LQR gain of the β-shifted model and the
// nominal closed-loop eigenvalues; plus the DOb-closed axis loops and the x-θ / y-φ cascades at
// hover on the nominal vehicle, and the Kalman filter's error poles.
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "amsys/control/analysis.hpp"
#include "amsys/control/controller.hpp"
#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/util/cli.hpp"
#include "amsys/util/errors.hpp"

namespace {

using namespace amsys;
using nlohmann::json;

json matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    rows.push_back(r);
  }
  return rows;
}

json row(const Eigen::RowVectorXd& v) {
  json r = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) r.push_back(v(i));
  return r;
}

json complex_list(const Eigen::VectorXcd& v) {
  json r = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) r.push_back({v(i).real(), v(i).imag()});
  return r;
}

// The vehicle file given, else the installed default when there is one, else the built-in values.
model::VehicleParams load_vehicle(std::string vehicle_file, const std::string& exe) {
  if (vehicle_file.empty()) {
    const std::string def = model::default_vehicle_file(exe);
    if (std::filesystem::exists(def)) vehicle_file = def;
  }
  return vehicle_file.empty() ? model::default_vehicle_params()
                              : model::load_vehicle_params(vehicle_file);
}

json profile_json(const control::ControllerProfile& profile) {
  json out;
  out["profile"] = profile.name;
  out["description"] = profile.description;
  out["source"] = profile.source;
  out["period_s"] = profile.period_s;
  out["feedforward"] = profile.feedforward;
  out["attitude_reference"] =
      profile.attitude_reference == control::AttitudeReferenceMode::kSmallAngle ? "small_angle"
                                                                                : "exact";
  return out;
}

json estimator_axis_json(const estimation::EstimatorConfig& ec, int i) {
  json a;
  a["axis"] = control::axis_name(i);
  if (ec.kind == estimation::EstimatorKind::kLpf) {
    a["velocity_cutoff_rad_s"] = ec.lpf_cutoff(i);
  } else {
    const estimation::KalmanAxis k = estimation::design_kalman_axis(
        ec.kf_inertia(i), ec.kf_accel_noise(i), ec.kf_disturbance_noise(i),
        ec.kf_measurement_std(i), ec.period_s);
    a["input_inertia"] = ec.kf_inertia(i);
    a["gain"] = row(k.gain.transpose());
    Eigen::VectorXcd poles(3);
    for (int j = 0; j < 3; ++j) poles(j) = k.error_poles_s[static_cast<std::size_t>(j)];
    a["error_poles"] = complex_list(poles);
    a["velocity_std"] = std::sqrt(k.covariance(1, 1));
  }
  return a;
}

json estimator_json(const estimation::EstimatorConfig& ec) {
  json est;
  est["type"] = estimation::to_string(ec.kind);
  json est_axes = json::array();
  for (int i = 0; i < control::kAxisCount; ++i) est_axes.push_back(estimator_axis_json(ec, i));
  est["axes"] = est_axes;
  return est;
}

// Infinite margins (no crossover) as null.
json finite_or_null(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json margins_json(const control::LoopMargins& m, double period_s) {
  return {{"gain_margin_db", finite_or_null(m.gain_margin_db)},
          {"phase_crossover_rad_s", finite_or_null(m.phase_crossover_rad_s)},
          {"phase_margin_deg", finite_or_null(m.phase_margin_deg)},
          {"gain_crossover_rad_s", finite_or_null(m.gain_crossover_rad_s)},
          {"delay_margin_s", finite_or_null(m.delay_margin_s)},
          {"delay_margin_periods", finite_or_null(m.delay_margin_s / period_s)}};
}

json axis_json(const control::ControllerProfile& profile, const control::ControllerDesign& design,
               int i) {
  const control::AxisTuning& t = profile.axes[static_cast<std::size_t>(i)];
  const control::LaguerreMpcDesign& d = design.axis(i).design;
  json a;
  a["axis"] = control::axis_name(i);
  a["loop"] = (i == model::kTheta || i == model::kPhi) ? "sigma" : "zeta";
  a["nominal_inertia"] = t.nominal_inertia;
  a["rigid_body_inertia"] = design.rigid_body_inertia()(i);
  a["dob_bandwidth"] = t.dob_bandwidth;
  a["laguerre"] = {{"pole", d.params.pole},
                   {"terms", d.params.terms},
                   {"horizon_s", d.params.horizon_s},
                   {"alpha", d.params.alpha},
                   {"beta", d.params.beta}};
  a["omega"] = matrix(d.omega);
  a["psi"] = matrix(d.psi);
  a["k_mpc"] = row(d.k_mpc);
  a["k_lqr"] = row(d.k_lqr);
  a["riccati"] = matrix(d.riccati);
  a["eigenvalues_nominal"] = complex_list(d.mpc_eigenvalues);
  a["eigenvalues_lqr"] = complex_list(d.lqr_eigenvalues);
  const Eigen::Matrix4d loop = control::axis_loop_matrix(
      design.rigid_body_inertia()(i), t.nominal_inertia, t.dob_bandwidth, d.k_mpc);
  a["eigenvalues_with_dob"] = complex_list(control::sorted_eigenvalues(loop));
  a["margins"] = margins_json(control::loop_margins(loop, 1, design.rigid_body_inertia()(i)),
                              profile.period_s);
  return a;
}

json design_json(const control::ControllerProfile& profile,
                 const control::ControllerDesign& design) {
  json out = profile_json(profile);
  out["estimator"] = estimator_json(design.estimator_config());
  json axes = json::array();
  for (int i = 0; i < control::kAxisCount; ++i) axes.push_back(axis_json(profile, design, i));
  out["axes"] = axes;
  out["cascades"] = {
      {"x_theta",
       complex_list(control::sorted_eigenvalues(control::cascade_matrix(design, model::kX)))},
      {"y_phi",
       complex_list(control::sorted_eigenvalues(control::cascade_matrix(design, model::kY)))}};
  // The cascades broken at the attitude torque (state 5, the attitude rate).
  out["cascade_margins"] = {
      {"x_theta", margins_json(control::loop_margins(control::cascade_matrix(design, model::kX), 5,
                                                     design.rigid_body_inertia()(model::kTheta)),
                               profile.period_s)},
      {"y_phi", margins_json(control::loop_margins(control::cascade_matrix(design, model::kY), 5,
                                                   design.rigid_body_inertia()(model::kPhi)),
                             profile.period_s)}};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace amsys;
  CLI::App app{
      "Prints the design of a controller profile as JSON: per axis the Laguerre parameters, "
      "Omega, Psi, K_mpc, the LQR gain of the beta-shifted model and the nominal closed-loop "
      "eigenvalues (complex numbers as [re, im]).",
      "amsys-design"};
  util::CommonOptions common;
  std::string profile_name = control::kDefaultProfile, vehicle_file;
  app.add_option("--profile", profile_name, "controller profile: paper, paper-stable, tuned, ...")
      ->capture_default_str();
  app.add_option("--config", common.config,
                 "controller profiles file (default: deploy/config/controller.yaml)");
  app.add_option("--vehicle", vehicle_file,
                 "vehicle parameters file for the nominal inertias (default: "
                 "deploy/config/vehicle.yaml)");
  util::add_log_option(app, common);

  return util::run_main(app, argc, argv, common, [&]() -> int {
    const std::string exe = argv[0];
    const std::string file =
        common.config.empty() ? control::default_controller_file(exe) : common.config;
    const control::ControllerProfile profile = control::load_controller_profile(file, profile_name);
    const control::ControllerDesign design(profile, load_vehicle(vehicle_file, exe));
    std::printf("%s\n", design_json(profile, design).dump(2).c_str());
    return kExitOk;
  });
}
