#pragma once
// The four vendor directions every transport test covers: same vendor both ways, and across.
#include <string>

#include "amsys/transport/transport.hpp"

namespace amsys::test {

struct Direction {
  transport::Vendor writer;
  transport::Vendor reader;
};
inline constexpr Direction kDirections[] = {
    {transport::Vendor::fastdds, transport::Vendor::fastdds},
    {transport::Vendor::cyclonedds, transport::Vendor::cyclonedds},
    {transport::Vendor::fastdds, transport::Vendor::cyclonedds},
    {transport::Vendor::cyclonedds, transport::Vendor::fastdds}};

inline std::string direction_name(const Direction& d) {
  return std::string(transport::vendor_name(d.writer)) + "_to_" +
         std::string(transport::vendor_name(d.reader));
}

}  // namespace amsys::test
