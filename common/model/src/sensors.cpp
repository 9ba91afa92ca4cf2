#include "amsys/model/sensors.hpp"

#include <cmath>
#include <numbers>

namespace amsys::model {

SensorNoise::SensorNoise(const Vec8& mean, const Vec8& std_dev, std::uint64_t seed)
    : mean_(mean), std_dev_(std_dev), rng_(seed) {}

void SensorNoise::reseed(std::uint64_t seed) {
  rng_.seed(seed);
  have_spare_ = false;
}

double SensorNoise::standard_normal() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  // Two uniforms from the top 53 bits; u1 in (0, 1] keeps the logarithm finite.
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * kScale;
  const double u2 = static_cast<double>(rng_() >> 11) * kScale;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_ = radius * std::sin(angle);
  have_spare_ = true;
  return radius * std::cos(angle);
}

Vec8 SensorNoise::sample() {
  Vec8 n;
  for (int i = 0; i < 8; ++i) n[i] = mean_[i] + std_dev_[i] * standard_normal();
  return n;
}

}  // namespace amsys::model
