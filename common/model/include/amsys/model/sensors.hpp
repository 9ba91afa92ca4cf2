#pragma once

#include <cstdint>
#include <random>

#include "amsys/model/types.hpp"

namespace amsys::model {

// Measurement model: q_measured = q_true + n with n_i ~ N(mean_i, std_i^2), independent per
// component and per sample (paper: mean 1e-3, std 5e-3). Seeded and reproducible: mt19937_64
// (fully specified by the standard) and a Box-Muller transform written here, so a seed gives the
// same sequence with any standard library.
class SensorNoise {
 public:
  SensorNoise(const Vec8& mean, const Vec8& std_dev, std::uint64_t seed);

  Vec8 sample();  // one noise vector n
  Vec8 measure(const Vec8& q_true) { return q_true + sample(); }
  void reseed(std::uint64_t seed);
  const Vec8& mean() const { return mean_; }
  const Vec8& std_dev() const { return std_dev_; }

 private:
  double standard_normal();
  Vec8 mean_;
  Vec8 std_dev_;
  std::mt19937_64 rng_;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace amsys::model
