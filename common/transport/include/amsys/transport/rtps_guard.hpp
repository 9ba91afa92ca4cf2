#pragma once
// A check of received RTPS datagrams, made before Fast DDS parses them (docs/reliability.md,
// "Malformed datagrams on the wire"). No DDS types: it reads bytes only.
#include <cstddef>
#include <cstdint>
#include <string_view>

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
