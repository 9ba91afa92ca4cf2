// amsys-design: prints the design a controller profile produces, as JSON: per axis the Laguerre
// parameters, Ω, Ψ, the unconstrained MPC gain, the LQR gain of the β-shifted model and the
// nominal closed-loop eigenvalues; plus the DOb-closed axis loops and the x-θ / y-φ cascades at
// hover on the nominal vehicle, and the Kalman filter's error poles.
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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
          {"min_phase_margin_deg", finite_or_null(m.min_phase_margin_deg)},
          {"min_phase_crossover_rad_s", finite_or_null(m.min_phase_crossover_rad_s)},
          {"delay_margin_periods", finite_or_null(m.delay_margin_s / period_s)}};
}

// The plant the margins with actuator are taken against (--plant-rotor-lag, --plant-servo-lag,
// --plant-loop-delay): lag constants in s, delay in periods.
struct PlantActuator {
  double rotor_up_s = 0.0, rotor_down_s = 0.0, servo_s = 0.0;
  int delay_periods = 0;
};

// docs/control.md §10.3: one axis with the controller's actuator model and the plant's lag and
// delay. A rotor axis is taken with the spin-up and with the braking constant; the one with the
// smaller delay margin is reported.
// One axis's loop with the profile's actuator model and estimator (kf) and the plant's delay;
// the plant lag is set by the caller. `kf` holds the Kalman filter the spec points to.
control::AxisLoopSpec axis_spec(const control::ControllerProfile& profile,
                                const control::ControllerDesign& design, int i,
                                const PlantActuator& plant, estimation::KalmanAxis& kf) {
  const control::AxisTuning& t = profile.axes[static_cast<std::size_t>(i)];
  const control::AxisMpc& a = design.axis(i);
  const control::ActuatorModelSettings& am = profile.actuator_model;
  control::AxisLoopSpec spec;
  spec.inertia = design.rigid_body_inertia()(i);
  spec.nominal_inertia = t.nominal_inertia;
  spec.dob_bandwidth = t.dob_bandwidth;
  spec.k_mpc = a.states == 4 ? Eigen::RowVectorXd(a.k_mpc4) : Eigen::RowVectorXd(a.k_mpc);
  spec.model_lag_s = am.axis_lag_s(i);
  spec.model_delay_s = am.loop_delay_periods * profile.period_s;
  spec.plant_delay_s = plant.delay_periods * profile.period_s;
  // With the profile's estimator when it is the Kalman filter (the lpf: exact velocity).
  const estimation::EstimatorConfig& ec = design.estimator_config();
  if (ec.kind == estimation::EstimatorKind::kKf) {
    kf = estimation::design_kalman_axis(ec.kf_inertia(i), ec.kf_accel_noise(i),
                                        ec.kf_disturbance_noise(i), ec.kf_measurement_std(i),
                                        ec.period_s);
    spec.kalman = &kf;
  }
  spec.period_s = profile.period_s;
  return spec;
}

// The plant lags an axis is taken with: a rotor axis with the spin-up and with the braking
// constant, a joint with the servo lag, x and y with none.
std::array<double, 2> plant_lags(int i, const PlantActuator& plant) {
  if (i == model::kZ || i == model::kPsi || i == model::kTheta || i == model::kPhi) {
    return {plant.rotor_up_s, plant.rotor_down_s};
  }
  if (i == model::kTheta1 || i == model::kTheta2) return {plant.servo_s, plant.servo_s};
  return {0.0, 0.0};
}

template <class F>
json worst_margins_json(const control::AxisLoopSpec& spec, const std::array<double, 2>& lags,
                        double period_s, F margins) {
  control::LoopMargins worst;
  double worst_lag = 0.0;
  for (int k = 0; k < 2; ++k) {
    const control::LoopMargins m = margins(lags[static_cast<std::size_t>(k)]);
    if (k == 0 || m.delay_margin_s < worst.delay_margin_s) {
      worst = m;
      worst_lag = lags[static_cast<std::size_t>(k)];
    }
  }
  json out = margins_json(worst, period_s);
  out["model_lag_s"] = spec.model_lag_s;
  out["model_delay_s"] = spec.model_delay_s;
  out["plant_lag_s"] = worst_lag;
  out["plant_delay_s"] = spec.plant_delay_s;
  return out;
}

// docs/control.md §10.3: one axis with the controller's actuator model and estimator and the
// plant's lag and delay. A rotor axis is taken with the spin-up and with the braking constant;
// the one with the smaller delay margin is reported.
json actuator_margins_json(const control::ControllerProfile& profile,
                           const control::ControllerDesign& design, int i,
                           const PlantActuator& plant) {
  estimation::KalmanAxis kf;
  control::AxisLoopSpec spec = axis_spec(profile, design, i, plant, kf);
  return worst_margins_json(spec, plant_lags(i, plant), profile.period_s, [&](double lag) {
    spec.plant_lag_s = lag;
    return control::axis_margins(spec);
  });
}

// The x-θ or y-φ cascade the same way, broken at the attitude torque.
json cascade_actuator_margins_json(const control::ControllerProfile& profile,
                                   const control::ControllerDesign& design, int position,
                                   const PlantActuator& plant, bool outer) {
  const int attitude = position == model::kX ? model::kTheta : model::kPhi;
  estimation::KalmanAxis kf_p, kf_a;
  const control::AxisLoopSpec p = axis_spec(profile, design, position, plant, kf_p);
  control::AxisLoopSpec a = axis_spec(profile, design, attitude, plant, kf_a);
  const model::VehicleParams& v = design.nominal_vehicle();
  const double weight = model::total_mass(v, false) * v.g;
  return worst_margins_json(a, plant_lags(attitude, plant), profile.period_s, [&](double lag) {
    a.plant_lag_s = lag;
    return outer ? control::cascade_outer_margins(p, a, weight)
                 : control::cascade_margins(p, a, weight);
  });
}

json axis_json(const control::ControllerProfile& profile, const control::ControllerDesign& design,
               int i, const PlantActuator& plant) {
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
  const control::AxisMpc& m = design.axis(i);
  if (m.states == 4) {
    a["lagged_design"] = {{"lag_s", m.lag_s},
                          {"k_mpc", row(m.lagged.k_mpc)},
                          {"k_lqr", row(m.lagged.k_lqr)},
                          {"eigenvalues_nominal", complex_list(m.lagged.mpc_eigenvalues)}};
  }
  // With the actuator model and the plant's lag and delay (no plant effect and no model: the
  // same loop as "margins").
  a["margins_with_actuator"] = actuator_margins_json(profile, design, i, plant);
  return a;
}

json design_json(const control::ControllerProfile& profile, const control::ControllerDesign& design,
                 const PlantActuator& plant) {
  json out = profile_json(profile);
  out["estimator"] = estimator_json(design.estimator_config());
  json axes = json::array();
  for (int i = 0; i < control::kAxisCount; ++i)
    axes.push_back(axis_json(profile, design, i, plant));
  out["axes"] = axes;
  const control::ActuatorModelSettings& am = profile.actuator_model;
  out["actuator_model"] = {{"rotor_lag_s", am.rotor_lag_s},
                           {"servo_lag_s", am.servo_lag_s},
                           {"attitude_lag_s", am.attitude_lag_s},
                           {"loop_delay_periods", am.loop_delay_periods}};
  out["plant_actuator"] = {{"rotor_lag_up_s", plant.rotor_up_s},
                           {"rotor_lag_down_s", plant.rotor_down_s},
                           {"servo_lag_s", plant.servo_s},
                           {"loop_delay_periods", plant.delay_periods}};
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
  out["cascade_margins_with_actuator"] = {
      {"x_theta", cascade_actuator_margins_json(profile, design, model::kX, plant, false)},
      {"y_phi", cascade_actuator_margins_json(profile, design, model::kY, plant, false)}};
  // Broken at the attitude reference: the position loop around the closed attitude loop.
  out["cascade_outer_margins_with_actuator"] = {
      {"x_theta", cascade_actuator_margins_json(profile, design, model::kX, plant, true)},
      {"y_phi", cascade_actuator_margins_json(profile, design, model::kY, plant, true)}};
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
  std::vector<double> plant_rotor_lag_ms;
  double plant_servo_lag_ms = 0.0;
  int plant_delay = 0;
  app.add_option("--plant-rotor-lag", plant_rotor_lag_ms,
                 "UP,DOWN: the plant's rotor lag in ms for margins_with_actuator (default 0,0)")
      ->delimiter(',')
      ->expected(2);
  app.add_option("--plant-servo-lag", plant_servo_lag_ms,
                 "the plant's servo lag in ms for margins_with_actuator (default 0)")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--plant-loop-delay", plant_delay,
                 "the plant's loop delay in periods for margins_with_actuator (default 0)")
      ->check(CLI::Range(0, 1000));
  util::add_log_option(app, common);

  return util::run_main(app, argc, argv, common, [&]() -> int {
    const std::string exe = argv[0];
    const std::string file =
        common.config.empty() ? control::default_controller_file(exe) : common.config;
    const control::ControllerProfile profile = control::load_controller_profile(file, profile_name);
    const control::ControllerDesign design(profile, load_vehicle(vehicle_file, exe));
    PlantActuator plant;
    if (!plant_rotor_lag_ms.empty()) {
      if (plant_rotor_lag_ms[0] < 0.0 || plant_rotor_lag_ms[1] < 0.0) {
        throw ConfigError("--plant-rotor-lag: the lags must not be negative");
      }
      plant.rotor_up_s = plant_rotor_lag_ms[0] * 1e-3;
      plant.rotor_down_s = plant_rotor_lag_ms[1] * 1e-3;
    }
    plant.servo_s = plant_servo_lag_ms * 1e-3;
    plant.delay_periods = plant_delay;
    std::printf("%s\n", design_json(profile, design, plant).dump(2).c_str());
    return kExitOk;
  });
}
