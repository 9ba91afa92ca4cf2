#pragma once

#include <random>

#include "amsys/model/types.hpp"

namespace amsys::model::testing {

// Random configuration with |theta|, |phi| < 1.2 rad (the range of docs/model.md §4 and §13).
inline Vec8 random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-2.0, 2.0), tilt(-1.2, 1.2), yaw(-3.1, 3.1),
      joint(-3.1, 3.1);
  Vec8 q;
  q << pos(rng), pos(rng), pos(rng), yaw(rng), tilt(rng), tilt(rng), joint(rng), joint(rng);
  return q;
}

inline Vec8 random_qd(std::mt19937_64& rng, double scale = 2.0) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec8 v;
  for (int i = 0; i < 8; ++i) v[i] = u(rng);
  return v;
}

inline Vec6 random_u(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> f(0.0, 8.0), t1(-0.7, 0.7), t2(-0.4, 0.4);
  Vec6 u;
  u << f(rng), f(rng), f(rng), f(rng), t1(rng), t2(rng);
  return u;
}

}  // namespace amsys::model::testing
