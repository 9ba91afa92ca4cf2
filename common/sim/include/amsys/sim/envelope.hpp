#pragma once
// The fault envelope (docs/control.md, "Fault envelope"): where passive fault tolerance holds,
// swept over fault size x actuator x onset x the plant's vehicle x noise seed, each point a
// closed-loop run of the scenario runner; and, on the same axes, the largest loss for which a
// hover trim exists at all within given actuator limits.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "amsys/control/profile.hpp"
#include "amsys/model/params.hpp"
#include "amsys/model/types.hpp"
#include "amsys/planning/scenario.hpp"

namespace amsys::sim {

struct EnvelopeAxes {
  std::vector<double> losses;         // efficiency loss 0..1 of the faulty actuator
  std::vector<int> actuators;         // 0..3 rotor1..rotor4, 4 joint1, 5 joint2
  std::vector<double> onsets_s;       // plant time of the fault
  std::vector<std::string> vehicles;  // the plant's vehicle file per point ("" = the nominal one)
  std::vector<std::uint64_t> seeds;   // noise seeds
  std::size_t size() const {
    return losses.size() * actuators.size() * onsets_s.size() * vehicles.size() * seeds.size();
  }
};

// What "holds" means for one point: no divergence, no step outside the controller's limits, and
// the end-effector's 0.5 s moving RMS error back under 1 cm within `recover_within_s` of the onset.
struct EnvelopeCriteria {
  double recover_within_s = 2.0;
};

struct EnvelopePoint {
  double loss = 0.0;
  int actuator = 0;
  double onset_s = 0.0;
  std::string vehicle;
  std::uint64_t seed = 1;
  bool diverged = false;
  std::optional<double> diverged_at_s;
  std::uint64_t limit_violations = 0;
  double peak_moving_rms_m = 0.0;           // after the onset
  std::optional<double> back_within_1cm_s;  // after the onset; nullopt: not by the end
  double ee_rms_m = 0.0;                    // whole run
  bool holds = false;
  bool give_up_heading = false;  // the profile's degradation (docs/control.md §9.5) was on
};

// The base scenario with one fault of `loss` on `actuator` at `onset_s` added (none for loss 0).
planning::Scenario envelope_scenario(const planning::Scenario& base, int actuator, double loss,
                                     double onset_s);

// Runs every point of the grid on `jobs` threads (0: one per core). `progress` (optional) is
// called after each point with the number done, from the worker threads (serialised).
std::vector<EnvelopePoint> run_envelope(const planning::Scenario& base,
                                        const model::VehicleParams& nominal,
                                        const control::ControllerProfile& profile,
                                        const EnvelopeAxes& axes, const EnvelopeCriteria& criteria,
                                        unsigned jobs,
                                        const std::function<void(std::size_t)>& progress = {});

// The largest efficiency loss of `actuator` for which a hover trim exists with every input inside
// [u_min, u_max]: the body level at q's yaw, the arm at q's joint angles, rows z..theta2 of
// B(q) u = G(q) solved with that actuator's gain 1 - loss. Bisection to 1e-4; 0 when even the
// fault-free trim is outside the limits, 1 when every loss short of 100 % is feasible.
double max_feasible_loss(const model::VehicleParams& vehicle, int actuator, bool payload,
                         const model::Vec8& q, const model::Vec6& u_min, const model::Vec6& u_max);

nlohmann::json envelope_json(const std::vector<EnvelopePoint>& points);

}  // namespace amsys::sim
