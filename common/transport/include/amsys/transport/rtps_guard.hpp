#pragma once
// A check of received RTPS datagrams, made before the vendor (Fast DDS, or Cyclone DDS without DDS
// Security) parses them (docs/reliability.md, "Malformed datagrams on the wire"). No DDS types: it
// reads bytes only.
#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string_view>
#include <unordered_map>

namespace amsys::transport {

// Why a datagram must not reach a Fast DDS 2.9 receiver, or empty when it may. Two kinds are
// refused; everything else, well-formed or not, is left to Fast DDS, which drops what it cannot
// parse:
//  - "statistics": it says it comes from an eProsima participant and holds a statistics
//    submessage (id 0x80) other than one of exactly 56 bytes of data that ends the datagram.
//    Fast DDS, built with its statistics module and assertions (as Debian builds it), looks for
//    that submessage and asserts that it ends the datagram: a wrong one aborts the process.
//  - "gap": a GAP submessage that declares more than kMaxGapRange sequence numbers irrelevant
//    (gapStart up to the set's base). A reliable reader visits every number of that range one by
//    one; a forged range of billions keeps its receive thread busy for a minute, and at the
//    service's real-time priority that thread starves the machine.
// The walk reaches every position that Fast DDS's does: with and without 4-byte alignment of
// submessage lengths, and past a zero length.
std::string_view rtps_drop_reason(const std::uint8_t* data, std::size_t size);

// The size of the data of Fast DDS's statistics submessage (a locator, a time stamp, a sequence).
inline constexpr std::size_t kFastddsStatisticsDataSize = 56;
// The longest GAP range passed: 2^20 samples, 17 minutes of a 1 kHz topic. A longer genuine one
// (a reader joining a writer that has written more) is not needed: the writer's heartbeat says
// which samples it still has, and the reader gives up the older ones from that.
inline constexpr std::int64_t kMaxGapRange = std::int64_t{1} << 20;

}  // namespace amsys::transport

namespace amsys::transport {

// The largest step of a writer's sequence number from one datagram to the next that passes without
// question (at 1 kHz, a quarter of a second of samples not heard), the run of steps beyond it after
// which the writer is followed, and how many writers are followed at most.
inline constexpr std::int64_t kMaxSequenceJump = 256;
inline constexpr int kFollowAfter = 5;
inline constexpr std::size_t kMaxTrackedWriters = 4096;

// Sequence numbers far ahead of a writer's stream, refused (docs/reliability.md, "Malformed
// datagrams on the wire"). A mutated datagram that keeps a genuine writer's id and puts its
// sequence number (a DATA's, a HEARTBEAT's first or last, a GAP's end) far ahead makes the readers
// of that writer take its real samples for old ones: a best-effort reader drops them until the real
// numbers catch up, a reliable one gives them up as lost. Per writer (GUID prefix and entity id,
// the prefix from the RTPS header or an INFO_SRC), this keeps the highest number taken and refuses
// a datagram with a number more than kMaxSequenceJump above it, unless it is the fifth of a run of
// such datagrams, each above the one before and within the jump of it: a writer heard again after
// a long cut is followed after five datagrams. The first datagram of an unknown writer is taken.
// Thread-safe (one mutex); at most kMaxTrackedWriters writers are followed, those not heard for
// 2 s making room for new ones.
class SequenceGuard {
 public:
  // True when the datagram is to be dropped.
  bool refuses(const std::uint8_t* data, std::size_t size, std::int64_t now_ns);

 private:
  using Key = std::array<std::uint8_t, 16>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept;
  };
  struct Stream {
    std::int64_t top = 0;      // the highest sequence number taken
    std::int64_t ahead = 0;    // the last of a run of numbers far ahead
    int ahead_count = 0;       // how long that run is
    std::int64_t seen_ns = 0;  // when last heard
  };
  // Whether `sn` of the writer `key` may pass; `checked`: a number that readers act on when it is
  // ahead (one that is not never refuses and is taken as the top only within the jump).
  bool allows(const Key& key, std::int64_t sn, bool checked, std::int64_t now_ns);
  void make_room(std::int64_t now_ns);

  std::mutex mutex_;
  std::unordered_map<Key, Stream, KeyHash> streams_;
};

}  // namespace amsys::transport
