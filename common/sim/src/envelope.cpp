#include "amsys/sim/envelope.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "amsys/model/actuators.hpp"
#include "amsys/model/dynamics.hpp"
#include "amsys/sim/runner.hpp"

namespace amsys::sim {

planning::Scenario envelope_scenario(const planning::Scenario& base, int actuator, double loss,
                                     double onset_s) {
  planning::Scenario sc = base;
  if (loss > 0.0) {
    planning::ScenarioEvent e;
    e.time_s = onset_s;
    e.type = planning::EventType::kFault;
    e.fault.actuator = actuator;
    e.fault.loss = loss;
    e.label = planning::actuator_name(actuator) + " -" +
              std::to_string(static_cast<int>(std::lround(loss * 100))) + "%";
    sc.events.push_back(e);
    std::stable_sort(sc.events.begin(), sc.events.end(),
                     [](const planning::ScenarioEvent& a, const planning::ScenarioEvent& b) {
                       return a.time_s < b.time_s;
                     });
  }
  return sc;
}

namespace {

EnvelopePoint run_point(const planning::Scenario& base, const model::VehicleParams& nominal,
                        const control::ControllerProfile& profile, const EnvelopeCriteria& criteria,
                        EnvelopePoint p) {
  const planning::Scenario sc = envelope_scenario(base, p.actuator, p.loss, p.onset_s);
  RunOptions o;
  o.seed = p.seed;
  o.plant_vehicle = p.vehicle;
  ScenarioRunner runner(sc, nominal, profile, o);
  const Metrics m = runner.run();
  p.diverged = m.diverged;
  p.diverged_at_s = m.diverged_at_s;
  p.limit_violations = m.limit_violation_steps;
  p.ee_rms_m = m.overall.ee_rms_m;
  bool recovered = true;
  if (p.loss > 0.0) {
    recovered = false;
    for (const RecoveryMetrics& r : m.recoveries) {
      if (std::abs(r.time_s - p.onset_s) > 1e-9) continue;
      p.peak_moving_rms_m = r.peak_moving_rms_m;
      p.back_within_1cm_s = r.under_1cm_s;
      recovered = r.under_1cm_s.has_value() && *r.under_1cm_s <= criteria.recover_within_s;
    }
  }
  p.holds = !p.diverged && p.limit_violations == 0 && recovered;
  p.give_up_heading = profile.degradation.give_up_heading;
  return p;
}

}  // namespace

std::vector<EnvelopePoint> run_envelope(const planning::Scenario& base,
                                        const model::VehicleParams& nominal,
                                        const control::ControllerProfile& profile,
                                        const EnvelopeAxes& axes, const EnvelopeCriteria& criteria,
                                        unsigned jobs,
                                        const std::function<void(std::size_t)>& progress) {
  std::vector<EnvelopePoint> points;
  points.reserve(axes.size());
  for (const std::string& vehicle : axes.vehicles) {
    for (const int actuator : axes.actuators) {
      for (const double onset : axes.onsets_s) {
        for (const double loss : axes.losses) {
          for (const std::uint64_t seed : axes.seeds) {
            EnvelopePoint p;
            p.loss = loss;
            p.actuator = actuator;
            p.onset_s = onset;
            p.vehicle = vehicle;
            p.seed = seed;
            points.push_back(p);
          }
        }
      }
    }
  }
  if (jobs == 0) jobs = std::max(1u, std::thread::hardware_concurrency());
  jobs = std::min<unsigned>(jobs, static_cast<unsigned>(std::max<std::size_t>(1, points.size())));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    for (std::size_t i = next++; i < points.size(); i = next++) {
      try {
        points[i] = run_point(base, nominal, profile, criteria, points[i]);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = points.size();
        return;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress) progress(done);
    }
  };
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  return points;
}

namespace {

bool hover_trim_feasible(const model::VehicleParams& v, int actuator, double loss, bool payload,
                         const model::Vec8& q, const model::Vec6& u_min, const model::Vec6& u_max) {
  model::ActuatorGains gains;
  if (actuator < 4) {
    gains.thrust_efficiency[static_cast<std::size_t>(actuator)] = 1.0 - loss;
  } else {
    gains.torque_efficiency[static_cast<std::size_t>(actuator - 4)] = 1.0 - loss;
  }
  const model::Mat86 b = model::input_matrix(v, q, gains);
  const model::Vec8 g = model::gravity_vector(v, q, payload);
  // Rows z, psi, theta, phi, theta1, theta2: six equations in six inputs (x, y are 0 = 0 level).
  const Eigen::Matrix<double, 6, 6> a = b.bottomRows<6>();
  const model::Vec6 u = a.colPivHouseholderQr().solve(g.tail<6>());
  if (!u.allFinite() || (a * u - g.tail<6>()).norm() > 1e-9 * (1.0 + g.norm())) return false;
  for (int j = 0; j < 6; ++j) {
    if (u[j] < u_min[j] - 1e-12 || u[j] > u_max[j] + 1e-12) return false;
  }
  return true;
}

}  // namespace

double max_feasible_loss(const model::VehicleParams& vehicle, int actuator, bool payload,
                         const model::Vec8& q_in, const model::Vec6& u_min,
                         const model::Vec6& u_max) {
  model::Vec8 q = q_in;
  q[model::kTheta] = 0.0;  // level
  q[model::kPhi] = 0.0;
  const auto ok = [&](double loss) {
    return hover_trim_feasible(vehicle, actuator, loss, payload, q, u_min, u_max);
  };
  if (!ok(0.0)) return 0.0;
  constexpr double kTop = 0.9999;
  if (ok(kTop)) return 1.0;
  double lo = 0.0, hi = kTop;  // ok(lo), !ok(hi): the trim grows monotonically with the loss
  while (hi - lo > 1e-4) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? lo : hi) = mid;
  }
  return lo;
}

nlohmann::json envelope_json(const std::vector<EnvelopePoint>& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const EnvelopePoint& p : points) {
    out.push_back({{"loss", p.loss},
                   {"actuator", planning::actuator_name(p.actuator)},
                   {"onset_s", p.onset_s},
                   {"vehicle", p.vehicle.empty() ? "nominal" : p.vehicle},
                   {"seed", p.seed},
                   {"holds", p.holds},
                   {"diverged", p.diverged},
                   {"diverged_at_s",
                    p.diverged_at_s ? nlohmann::json(*p.diverged_at_s) : nlohmann::json(nullptr)},
                   {"limit_violations", p.limit_violations},
                   {"peak_moving_rms_m", p.peak_moving_rms_m},
                   {"back_within_1cm_s", p.back_within_1cm_s ? nlohmann::json(*p.back_within_1cm_s)
                                                             : nlohmann::json(nullptr)},
                   {"ee_rms_m", p.ee_rms_m},
                   {"give_up_heading", p.give_up_heading}});
  }
  return out;
}

}  // namespace amsys::sim
