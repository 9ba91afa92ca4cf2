#pragma once
// What the lockstep tests that compare a DDS run with amsys-sim share: the three vendor
// assignments of the loop, and the comparison of the recorder's metrics.json with amsys-sim's.
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "system.hpp"

namespace amsys::test {

struct LoopDeployment {
  const char* name;
  Vendors vendors;
  const char* recorder;
};
// all-fastdds, all-cyclonedds, and mixed-vendor (plant and estimator on Cyclone DDS, the rest on
// Fast DDS), as deploy/deployments/.
inline const LoopDeployment kLoopDeployments[] = {
    {"all_fastdds", {}, "fastdds"},
    {"all_cyclonedds",
     {"cyclonedds", "cyclonedds", "cyclonedds", "cyclonedds", "cyclonedds"},
     "cyclonedds"},
    {"mixed_vendor", {"cyclonedds", "cyclonedds", "fastdds", "fastdds", "fastdds"}, "fastdds"},
};

// Every value of amsys-sim's metrics.json but the run's own (wall time, real-time factor, file
// names) against the recorder's: "path: sim value vs recorded value" for each difference.
inline void compare_metrics(const nlohmann::json& sim, const nlohmann::json& rec,
                            const std::string& path, std::vector<std::string>& diffs) {
  if (sim.is_object()) {
    for (const auto& [key, value] : sim.items()) {
      if (path.empty() && (key == "run" || key == "real_time_factor" || key == "wall_time_s")) {
        continue;
      }
      if (!rec.is_object() || !rec.contains(key)) {
        diffs.push_back(path + "/" + key + ": missing from the recording");
        continue;
      }
      compare_metrics(value, rec[key], path + "/" + key, diffs);
    }
  } else if (sim.is_array()) {
    if (!rec.is_array() || rec.size() != sim.size()) {
      diffs.push_back(path + ": " + sim.dump() + " vs " + rec.dump());
      return;
    }
    for (std::size_t i = 0; i < sim.size(); ++i) {
      compare_metrics(sim[i], rec[i], path + "/" + std::to_string(i), diffs);
    }
  } else if (sim != rec) {
    diffs.push_back(path + ": " + sim.dump() + " vs " + rec.dump());
  }
}

// FILE parsed, or a discarded value (is_discarded()) when it does not parse, null when missing.
inline nlohmann::json read_json(const std::string& file) {
  std::ifstream in(file);
  if (!in) return nlohmann::json{};
  return nlohmann::json::parse(in, nullptr, false);
}

}  // namespace amsys::test
