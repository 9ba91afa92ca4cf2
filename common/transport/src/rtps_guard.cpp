#include "amsys/transport/rtps_guard.hpp"

#include <cstring>

namespace amsys::transport {
namespace {

constexpr std::size_t kHeaderSize = 20;  // "RTPS", version, vendor, GUID prefix
constexpr std::uint8_t kPad = 0x01;
constexpr std::uint8_t kGap = 0x08;
constexpr std::uint8_t kInfoTs = 0x09;
constexpr std::uint8_t kStatistics = 0x80;

std::uint32_t u32(const std::uint8_t* p, bool little) {
  return little
             ? static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                   static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24
             : static_cast<std::uint32_t>(p[3]) | static_cast<std::uint32_t>(p[2]) << 8 |
                   static_cast<std::uint32_t>(p[1]) << 16 | static_cast<std::uint32_t>(p[0]) << 24;
}

// An RTPS sequence number: a signed high word, then an unsigned low word.
std::int64_t sequence_number(const std::uint8_t* p, bool little) {
  const auto high = static_cast<std::int32_t>(u32(p, little));
  return static_cast<std::int64_t>(high) * (std::int64_t{1} << 32) + u32(p + 4, little);
}

// One walk of the submessages; `aligned`: lengths rounded up to 4 bytes, as Fast DDS's statistics
// walk does (an unaligned walk covers a receiver that does not round).
std::string_view walk(const std::uint8_t* data, std::size_t size, bool aligned, bool eprosima) {
  std::size_t pos = kHeaderSize;
  while (pos + 4 <= size) {
    const std::uint8_t id = data[pos];
    const bool little = (data[pos + 1] & 0x01) != 0;
    const std::size_t length = little
                                   ? static_cast<std::size_t>(data[pos + 2] | (data[pos + 3] << 8))
                                   : static_cast<std::size_t>((data[pos + 2] << 8) | data[pos + 3]);
    pos += 4;
    if (eprosima && id == kStatistics) {
      if (length == kFastddsStatisticsDataSize && pos + length == size) return {};
      return "statistics";
    }
    // readerId, writerId, gapStart, then the set's base (8 bytes each for the numbers).
    if (id == kGap && pos + 24 <= size) {
      const std::int64_t start = sequence_number(data + pos + 8, little);
      const std::int64_t base = sequence_number(data + pos + 16, little);
      if (base > start && (start < 0 || base - start > kMaxGapRange)) return "gap";
    }
    // A zero length means "to the end" for all but PAD and INFO_TS; one receiver stops there,
    // another reads on from here: reading on reaches the positions of both.
    if (length == 0 && id != kPad && id != kInfoTs) continue;
    pos += aligned ? (length + 3) & ~std::size_t{3} : length;
  }
  return {};
}

}  // namespace

std::string_view rtps_drop_reason(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < kHeaderSize) return {};
  if (std::memcmp(data, "RTPS", 4) != 0) return {};
  // Fast DDS reads its statistics submessage only in messages from eProsima's vendor id (1.15).
  const bool eprosima = data[6] == 0x01 && data[7] == 0x0F;
  if (const std::string_view why = walk(data, size, true, eprosima); !why.empty()) return why;
  return walk(data, size, false, eprosima);
}

}  // namespace amsys::transport
