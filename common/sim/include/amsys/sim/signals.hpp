#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "amsys/sim/step_record.hpp"
#include "amsys/util/csv.hpp"

namespace amsys::sim {

// The CSV layout shared by amsys-sim and the recorder, read by amsys-report: one file per signal
// group, first columns "seq" and "t[s]", every other column named with its unit.
enum class SignalGroup {
  kTruth,
  kMeasurement,
  kEstimate,
  kReference,
  kCommand,
  kDob,
  kFaults,
  kConstraints
};
inline constexpr std::array<SignalGroup, 8> kAllSignalGroups = {
    SignalGroup::kTruth,     SignalGroup::kMeasurement, SignalGroup::kEstimate,
    SignalGroup::kReference, SignalGroup::kCommand,     SignalGroup::kDob,
    SignalGroup::kFaults,    SignalGroup::kConstraints};

std::string group_file_name(SignalGroup group);  // "truth.csv", …
std::vector<std::string> group_columns(SignalGroup group);
// Appends the group's values of `r` (same order as group_columns) as one row.
void write_group_row(util::CsvWriter& csv, SignalGroup group, const StepRecord& r);

// Writes every group to DIR/<group>.csv, one row every `decimation` steps (1 = every step).
class SignalRecorder {
 public:
  // Creates DIR if needed; throws std::runtime_error naming the file on failure.
  SignalRecorder(const std::string& dir, int decimation);
  void record(const StepRecord& r);
  void close();  // flushes every file; throws on a write error

 private:
  int decimation_ = 1;
  std::array<std::unique_ptr<util::CsvWriter>, kAllSignalGroups.size()> files_;
};

}  // namespace amsys::sim
