#include "amsys/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <stdexcept>

namespace amsys::sim {

namespace {

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json stats_json(const ErrorStats& s) {
  return {{"samples", s.samples},
          {"ee_position_rms_m", s.ee_rms_m},
          {"ee_position_max_m", s.ee_max_m},
          {"ee_orientation_rms_rad", s.rot_rms_rad},
          {"ee_orientation_max_rad", s.rot_max_rad}};
}

const char* kActuators[6] = {"rotor1", "rotor2", "rotor3", "rotor4", "joint1", "joint2"};
const char* kZeta[6] = {"x", "y", "z", "psi", "theta1", "theta2"};

}  // namespace

nlohmann::json to_json(const Metrics& m) {
  nlohmann::json j;
  j["scenario"] = m.scenario;
  j["steps"] = m.steps;
  j["period_s"] = m.period_s;
  j["simulated_s"] = m.simulated_s;
  j["diverged"] = m.diverged;
  j["diverged_at_s"] = optional_number(m.diverged_at_s);
  j["divergence_reason"] = m.divergence_reason;
  j["overall"] = stats_json(m.overall);
  j["phases"] = nlohmann::json::array();
  for (const PhaseMetrics& p : m.phases) {
    nlohmann::json pj = stats_json(p.error);
    pj["name"] = p.name;
    pj["t0_s"] = p.t0_s;
    pj["t1_s"] = p.t1_s;
    j["phases"].push_back(pj);
  }
  j["goals"] = nlohmann::json::array();
  for (const GoalMetrics& g : m.goals) {
    j["goals"].push_back({{"start_s", g.start_s},
                          {"end_s", g.end_s},
                          {"max_error_from_3s_after_m", g.max_error_from_3s_after_m}});
  }
  j["recovery"] = nlohmann::json::array();
  for (const RecoveryMetrics& r : m.recoveries) {
    j["recovery"].push_back({{"event", r.event},
                             {"time_s", r.time_s},
                             {"window_end_s", r.window_end_s},
                             {"peak_moving_rms_m", r.peak_moving_rms_m},
                             {"under_1cm_s", optional_number(r.under_1cm_s)},
                             {"under_1p5cm_s", optional_number(r.under_1p5cm_s)}});
  }
  nlohmann::json z;
  for (int i = 0; i < 6; ++i) z[kZeta[i]] = m.zeta_rms[i];
  j["zeta_tracking_rms"] = z;
  j["max_abs_theta_rad"] = m.max_abs_theta_rad;
  j["max_abs_phi_rad"] = m.max_abs_phi_rad;
  nlohmann::json inputs = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    inputs.push_back({{"actuator", kActuators[i]},
                      {"min", m.u_seen_min[i]},
                      {"max", m.u_seen_max[i]},
                      {"limit_min", m.u_limit_min[i]},
                      {"limit_max", m.u_limit_max[i]},
                      {"violations", m.limit_violations[i]}});
  }
  j["inputs"] = inputs;
  j["limit_violation_steps"] = m.limit_violation_steps;
  j["clamps"] = {{"last_guard_steps", m.guard_clip_steps},
                 {"last_guard_fraction", m.guard_clip_fraction},
                 {"plant_steps", m.plant_clip_steps}};
  j["constraints"] = {{"steps_with_active", m.steps_with_active_constraints},
                      {"max_active", m.max_active_constraints},
                      {"mean_qp_iterations", m.mean_qp_iterations},
                      {"max_qp_iterations", m.max_qp_iterations}};
  j["wall_time_s"] = m.wall_time_s;
  j["real_time_factor"] = m.real_time_factor;
  return j;
}

MetricsAccumulator::MetricsAccumulator(const planning::Scenario& scenario, const Vec6& u_min,
                                       const Vec6& u_max)
    : MetricsAccumulator(scenario, u_min, u_max, Options{}) {}

MetricsAccumulator::MetricsAccumulator(const planning::Scenario& scenario, const Vec6& u_min,
                                       const Vec6& u_max, const Options& options)
    : scenario_(scenario), options_(options) {
  metrics_.scenario = scenario.name;
  metrics_.period_s = scenario.control_period_s();
  metrics_.u_limit_min = u_min;
  metrics_.u_limit_max = u_max;
  metrics_.u_seen_min = Vec6::Constant(std::numeric_limits<double>::infinity());
  metrics_.u_seen_max = Vec6::Constant(-std::numeric_limits<double>::infinity());

  // Phase boundaries: every goal start and end and every event; coinciding ones share a phase.
  std::map<double, Boundary> at;
  auto put = [&](double t, const std::string& name, bool opens, bool ends) {
    auto [it, fresh] = at.try_emplace(t, Boundary{t, name, opens, ends});
    if (!fresh) {
      it->second.name += " + " + name;
      it->second.opens_recovery = it->second.opens_recovery || opens;
      it->second.ends_recovery = it->second.ends_recovery || ends;
    }
  };
  put(0.0, "hover", false, false);
  for (std::size_t i = 0; i < scenario.goals.size(); ++i) {
    const auto& g = scenario.goals[i];
    put(g.start_s, "goal " + std::to_string(i + 1) + " move", false, true);
    if (g.start_s + g.duration_s < scenario.duration_s) {
      put(g.start_s + g.duration_s, "goal " + std::to_string(i + 1) + " reached", false, false);
    }
    GoalMetrics gm;
    gm.start_s = g.start_s;
    gm.end_s = g.start_s + g.duration_s;
    metrics_.goals.push_back(gm);
  }
  // Every event changes the plant (a repair too); a temporary fault also ends by itself.
  for (const planning::ScenarioEvent& e : scenario.events) {
    put(e.time_s, e.label, true, true);
    if (e.type == planning::EventType::kFault && std::isfinite(e.fault.duration_s) &&
        e.time_s + e.fault.duration_s < scenario.duration_s) {
      put(e.time_s + e.fault.duration_s, planning::actuator_name(e.fault.actuator) + " restored",
          true, true);
    }
  }
  for (auto& [t, b] : at) boundaries_.push_back(b);
  for (std::size_t i = 0; i < boundaries_.size(); ++i) {
    PhaseMetrics p;
    p.name = boundaries_[i].name;
    p.t0_s = boundaries_[i].t_s;
    p.t1_s = i + 1 < boundaries_.size() ? boundaries_[i + 1].t_s : scenario.duration_s;
    metrics_.phases.push_back(p);
  }
  phase_sq_ee_.assign(metrics_.phases.size(), 0.0);
  phase_sq_rot_.assign(metrics_.phases.size(), 0.0);
  ee_error_.reserve(static_cast<std::size_t>(scenario.duration_s * scenario.control_rate_hz) + 2);
}

bool MetricsAccumulator::add(const StepRecord& r) {
  Metrics& m = metrics_;
  if (m.diverged) return false;
  ++m.steps;
  m.simulated_s = r.t_s;
  const double e = r.ee_position_error_m, rot = r.ee_orientation_error_rad;

  if (!r.q.allFinite() || !r.qd.allFinite() || !std::isfinite(e) || !r.u.allFinite()) {
    m.diverged = true;
    m.divergence_reason = "non-finite state or command";
  } else if (std::max(std::abs(r.q[4]), std::abs(r.q[5])) > options_.divergence_angle_rad) {
    m.diverged = true;
    m.divergence_reason =
        "|theta| or |phi| above " + std::to_string(options_.divergence_angle_rad) + " rad";
  } else if (e > options_.divergence_error_m) {
    m.diverged = true;
    m.divergence_reason =
        "end-effector error above " + std::to_string(options_.divergence_error_m) + " m";
  }
  if (m.diverged) m.diverged_at_s = r.t_s;

  const double ef = std::isfinite(e) ? e : 1e9;
  ee_error_.push_back(ef);
  sq_ee_ += ef * ef;
  sq_rot_ += rot * rot;
  m.overall.ee_max_m = std::max(m.overall.ee_max_m, ef);
  m.overall.rot_max_rad = std::max(m.overall.rot_max_rad, rot);
  while (phase_ + 1 < m.phases.size() && r.t_s >= m.phases[phase_ + 1].t0_s) ++phase_;
  PhaseMetrics& p = m.phases[phase_];
  ++p.error.samples;
  phase_sq_ee_[phase_] += ef * ef;
  phase_sq_rot_[phase_] += rot * rot;
  p.error.ee_max_m = std::max(p.error.ee_max_m, ef);
  p.error.rot_max_rad = std::max(p.error.rot_max_rad, rot);
  for (std::size_t i = 0; i < m.goals.size(); ++i) {
    const double from = m.goals[i].end_s + 3.0;
    const double to = i + 1 < m.goals.size() ? m.goals[i + 1].start_s : scenario_.duration_s + 1.0;
    if (r.t_s >= from && r.t_s < to) {
      m.goals[i].max_error_from_3s_after_m = std::max(m.goals[i].max_error_from_3s_after_m, ef);
    }
  }

  const int zeta_q[6] = {0, 1, 2, 3, 6, 7};
  for (int i = 0; i < 6; ++i) {
    const double d = r.q[zeta_q[i]] - r.reference.position[i];
    zeta_sq_[i] += d * d;
  }
  m.max_abs_theta_rad = std::max(m.max_abs_theta_rad, std::abs(r.q[4]));
  m.max_abs_phi_rad = std::max(m.max_abs_phi_rad, std::abs(r.q[5]));

  bool violated = false;
  for (int i = 0; i < 6; ++i) {
    m.u_seen_min[i] = std::min(m.u_seen_min[i], r.u[i]);
    m.u_seen_max[i] = std::max(m.u_seen_max[i], r.u[i]);
    if (r.u[i] < m.u_limit_min[i] - options_.limit_tolerance ||
        r.u[i] > m.u_limit_max[i] + options_.limit_tolerance || !std::isfinite(r.u[i])) {
      ++m.limit_violations[i];
      violated = true;
    }
  }
  m.limit_violation_steps += violated ? 1 : 0;
  m.guard_clip_steps += r.guard_clipped ? 1 : 0;
  m.plant_clip_steps += r.plant_clipped ? 1 : 0;
  m.steps_with_active_constraints += r.active_constraints > 0 ? 1 : 0;
  m.max_active_constraints = std::max(m.max_active_constraints, r.active_constraints);
  m.max_qp_iterations = std::max(m.max_qp_iterations, r.qp_iterations);
  qp_iterations_sum_ += r.qp_iterations;
  return !m.diverged;
}

Metrics MetricsAccumulator::finish(double wall_time_s) const {
  Metrics m = metrics_;
  const double n = static_cast<double>(std::max<std::uint64_t>(m.steps, 1));
  m.overall.samples = m.steps;
  m.overall.ee_rms_m = std::sqrt(sq_ee_ / n);
  m.overall.rot_rms_rad = std::sqrt(sq_rot_ / n);
  for (std::size_t i = 0; i < m.phases.size(); ++i) {
    const double k = static_cast<double>(std::max<std::size_t>(m.phases[i].error.samples, 1));
    m.phases[i].error.ee_rms_m = std::sqrt(phase_sq_ee_[i] / k);
    m.phases[i].error.rot_rms_rad = std::sqrt(phase_sq_rot_[i] / k);
  }
  for (int i = 0; i < 6; ++i) m.zeta_rms[i] = std::sqrt(zeta_sq_[i] / n);
  m.guard_clip_fraction = static_cast<double>(m.guard_clip_steps) / n;
  m.mean_qp_iterations = qp_iterations_sum_ / n;
  if (m.steps == 0) {
    m.u_seen_min.setZero();
    m.u_seen_max.setZero();
  }
  m.wall_time_s = wall_time_s;
  m.real_time_factor = wall_time_s > 0.0 ? (m.steps * m.period_s) / wall_time_s : 0.0;

  // Moving RMS over the trailing window, from prefix sums of the squared error.
  const std::size_t count = ee_error_.size();
  const std::size_t w = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(options_.recovery_window_s / m.period_s)));
  std::vector<double> prefix(count + 1, 0.0);
  for (std::size_t k = 0; k < count; ++k) prefix[k + 1] = prefix[k] + ee_error_[k] * ee_error_[k];
  auto moving_rms = [&](std::size_t k) {
    const std::size_t lo = k + 1 >= w ? k + 1 - w : 0;
    return std::sqrt(std::max(0.0, prefix[k + 1] - prefix[lo]) / static_cast<double>(k + 1 - lo));
  };
  const double dt = m.period_s;
  auto index_of = [&](double t) {
    return static_cast<std::size_t>(std::max(0.0, std::ceil(t / dt - 1e-9)));
  };
  for (std::size_t b = 0; b < boundaries_.size(); ++b) {
    if (!boundaries_[b].opens_recovery) continue;
    RecoveryMetrics rec;
    rec.event = boundaries_[b].name;
    rec.time_s = boundaries_[b].t_s;
    rec.window_end_s = scenario_.duration_s;
    for (std::size_t n2 = b + 1; n2 < boundaries_.size(); ++n2) {
      if (boundaries_[n2].ends_recovery) {
        rec.window_end_s = boundaries_[n2].t_s;
        break;
      }
    }
    const std::size_t k0 = index_of(rec.time_s);
    const std::size_t k1 = std::min(index_of(rec.window_end_s), count);  // exclusive
    const bool complete = !m.diverged && index_of(rec.window_end_s) <= count;
    for (double threshold : {0.01, 0.015}) {
      std::optional<double> t_back;
      if (k0 < k1 && complete) {
        std::optional<std::size_t> last_above;
        for (std::size_t k = k0; k < k1; ++k) {
          if (moving_rms(k) >= threshold) last_above = k;
        }
        if (!last_above) {
          t_back = 0.0;
        } else if (*last_above + 1 < k1) {
          t_back = (static_cast<double>(*last_above + 1)) * dt - rec.time_s;
        }
      }
      (threshold == 0.01 ? rec.under_1cm_s : rec.under_1p5cm_s) = t_back;
    }
    for (std::size_t k = k0; k < k1; ++k)
      rec.peak_moving_rms_m = std::max(rec.peak_moving_rms_m, moving_rms(k));
    m.recoveries.push_back(rec);
  }
  return m;
}

void write_metrics_json(const std::string& dir, const Metrics& m, const nlohmann::json& run) {
  nlohmann::json j = to_json(m);
  j["run"] = run;
  const std::string path = dir + "/metrics.json";
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot create file");
  f << j.dump(2) << '\n';
  if (!f) throw std::runtime_error(path + ": write error");
}

}  // namespace amsys::sim
