#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace amsys::model {

// Fixed-size types for the control path (no heap allocation). Generalized coordinates are
// q = [x, y, z, psi, theta, phi, theta1, theta2], inputs u = [F1, F2, F3, F4, tau_m1, tau_m2].
using Vec3 = Eigen::Matrix<double, 3, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat3 = Eigen::Matrix<double, 3, 3>;
using Mat8 = Eigen::Matrix<double, 8, 8>;
using Mat86 = Eigen::Matrix<double, 8, 6>;
using Mat38 = Eigen::Matrix<double, 3, 8>;
using Mat68 = Eigen::Matrix<double, 6, 8>;

// Indices into q.
inline constexpr int kX = 0;
inline constexpr int kY = 1;
inline constexpr int kZ = 2;
inline constexpr int kPsi = 3;
inline constexpr int kTheta = 4;
inline constexpr int kPhi = 5;
inline constexpr int kTheta1 = 6;
inline constexpr int kTheta2 = 7;

}  // namespace amsys::model
