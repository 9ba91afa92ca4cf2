#include "amsys/transport/rtps_guard.hpp"

#include <algorithm>
#include <cstring>
#include <iterator>
#include <limits>

namespace amsys::transport {
namespace {

constexpr std::size_t kHeaderSize = 20;  // "RTPS", version, vendor, GUID prefix
constexpr std::uint8_t kPad = 0x01;
constexpr std::uint8_t kHeartbeat = 0x07;
constexpr std::uint8_t kInfoSrc = 0x0C;
constexpr std::uint8_t kData = 0x15;
constexpr std::uint8_t kDataFrag = 0x16;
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

// b - a <= kMaxSequenceJump, without overflow.
bool within_jump(std::int64_t a, std::int64_t b) {
  return static_cast<__int128>(b) - a <= kMaxSequenceJump;
}

// A submessage header (id, flags, octetsToNextHeader) at `pos`; the caller has checked that its
// four bytes are there.
struct Submessage {
  std::uint8_t id;
  bool little;  // the endianness flag
  std::size_t length;
  // A zero length means "to the end of the message" for every submessage but PAD and INFO_TS.
  bool to_the_end() const { return length == 0 && id != kPad && id != kInfoTs; }
};

Submessage submessage_at(const std::uint8_t* data, std::size_t pos) {
  const bool little = (data[pos + 1] & 0x01) != 0;
  const std::size_t length = little
                                 ? static_cast<std::size_t>(data[pos + 2] | (data[pos + 3] << 8))
                                 : static_cast<std::size_t>((data[pos + 2] << 8) | data[pos + 3]);
  return {data[pos], little, length};
}

std::int64_t less_one(std::int64_t sn) {
  return sn > std::numeric_limits<std::int64_t>::min() ? sn - 1 : sn;
}

// One walk of the submessages; `aligned`: lengths rounded up to 4 bytes, as Fast DDS's statistics
// walk does (an unaligned walk covers a receiver that does not round).
std::string_view walk(const std::uint8_t* data, std::size_t size, bool aligned, bool eprosima) {
  std::size_t pos = kHeaderSize;
  while (pos + 4 <= size) {
    const Submessage sub = submessage_at(data, pos);
    const auto [id, little, length] = sub;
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
    // "To the end": one receiver stops there, another reads on from here; reading on reaches
    // the positions of both.
    if (sub.to_the_end()) continue;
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

std::size_t SequenceGuard::KeyHash::operator()(const Key& k) const noexcept {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (std::uint8_t b : k) h = (h ^ b) * 1099511628211ull;
  return static_cast<std::size_t>(h);
}

void SequenceGuard::make_room(std::int64_t now_ns) {
  for (auto it = streams_.begin(); it != streams_.end();) {
    it = now_ns - it->second.seen_ns > 2'000'000'000 ? streams_.erase(it) : std::next(it);
  }
}

bool SequenceGuard::allows(const Key& key, std::int64_t sn, bool checked, std::int64_t now_ns) {
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    if (streams_.size() >= kMaxTrackedWriters) make_room(now_ns);
    if (streams_.size() < kMaxTrackedWriters) streams_.emplace(key, Stream{sn, 0, 0, now_ns});
    return true;
  }
  Stream& s = it->second;
  s.seen_ns = now_ns;
  if (sn <= s.top || within_jump(s.top, sn)) {
    s.top = std::max(s.top, sn);
    if (checked) s.ahead_count = 0;
    return true;
  }
  if (!checked) return true;  // a heartbeat's last number: harmless far ahead, not taken as top
  const bool continues = s.ahead_count > 0 && sn > s.ahead && within_jump(s.ahead, sn);
  s.ahead_count = continues ? s.ahead_count + 1 : 1;
  s.ahead = sn;
  if (s.ahead_count < kFollowAfter) return false;
  s.top = sn;  // a stream heard again after a long silence
  s.ahead_count = 0;
  return true;
}

bool SequenceGuard::refuses(const std::uint8_t* data, std::size_t size, std::int64_t now_ns) {
  if (data == nullptr || size < kHeaderSize || std::memcmp(data, "RTPS", 4) != 0) return false;
  Key key{};
  std::memcpy(key.data(), data + 8, 12);  // the header's GUID prefix
  // The numbers this datagram says of each writer. Checked: a DATA's or DATA_FRAG's number, a
  // HEARTBEAT's first (less one: what the readers give up below it), a GAP's end. Not checked: a
  // HEARTBEAT's last, which a reader only asks for and which a first datagram takes as the top.
  struct Said {
    Key key;
    std::int64_t sn;
    bool checked;
  };
  std::array<Said, 32> said{};
  std::size_t n = 0;
  std::size_t pos = kHeaderSize;
  while (pos + 4 <= size && n + 2 <= said.size()) {
    const Submessage sub = submessage_at(data, pos);
    const auto [id, little, length] = sub;
    pos += 4;
    const std::size_t end = sub.to_the_end() ? size : pos + length;
    if (end > size) break;  // Fast DDS stops here too
    if (id == kInfoSrc && end - pos >= 20) std::memcpy(key.data(), data + pos + 8, 12);
    auto writer = [&](std::size_t at) {
      Key k = key;
      std::memcpy(k.data() + 12, data + at, 4);
      return k;
    };
    if ((id == kData || id == kDataFrag) && end - pos >= 20) {
      said[n++] = {writer(pos + 8), sequence_number(data + pos + 12, little), true};
    } else if (id == kHeartbeat && end - pos >= 24) {
      // The last first: a writer's first datagram then starts its stream at its newest sample.
      said[n++] = {writer(pos + 4), sequence_number(data + pos + 16, little), false};
      said[n++] = {writer(pos + 4), less_one(sequence_number(data + pos + 8, little)), true};
    } else if (id == kGap && end - pos >= 24) {
      said[n++] = {writer(pos + 4), less_one(sequence_number(data + pos + 16, little)), true};
    }
    if (end == size) break;
    pos += (length + 3) & ~std::size_t{3};
  }
  if (n == 0) return false;
  std::lock_guard lock(mutex_);
  bool refused = false;
  for (std::size_t i = 0; i < n; ++i) {
    refused = !allows(said[i].key, said[i].sn, said[i].checked, now_ns) || refused;
  }
  return refused;
}

}  // namespace amsys::transport
