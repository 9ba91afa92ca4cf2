// The check of received datagrams in front of Fast DDS (amsys/transport/rtps_guard.hpp,
// docs/reliability.md, "Malformed datagrams on the wire"): which datagrams it drops, and a real
// Fast DDS participant of this process that receives them over loopback and goes on.
#include "amsys/transport/rtps_guard.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "amsys/transport/transport.hpp"
#include "process.hpp"

using namespace std::chrono_literals;
using namespace amsys;
using namespace amsys::transport;

namespace {

using Bytes = std::vector<std::uint8_t>;

// An RTPS header; vendor 1.15 is eProsima's (Fast DDS), 1.16 Eclipse's (Cyclone DDS).
Bytes header(std::uint8_t vendor_minor = 0x0F) {
  Bytes b = {'R', 'T', 'P', 'S', 2, 3, 0x01, vendor_minor};
  for (int i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(0x10 + i));
  return b;
}

// A submessage: id, flags (bit 0: little endian), the length field, then `body` bytes of data.
void add(Bytes& b, std::uint8_t id, std::uint16_t length, std::size_t body, bool little = true) {
  b.push_back(id);
  b.push_back(little ? 0x01 : 0x00);
  if (little) {
    b.push_back(static_cast<std::uint8_t>(length & 0xFF));
    b.push_back(static_cast<std::uint8_t>(length >> 8));
  } else {
    b.push_back(static_cast<std::uint8_t>(length >> 8));
    b.push_back(static_cast<std::uint8_t>(length & 0xFF));
  }
  b.resize(b.size() + body, 0x00);
}

constexpr std::uint8_t kInfoTs = 0x09, kData = 0x15, kPad = 0x01, kStats = 0x80;

// What a Fast DDS participant sends: INFO_TS, DATA, and its statistics submessage last.
Bytes fastdds_like(std::uint16_t stats_length = 56, std::size_t stats_body = 56) {
  Bytes b = header();
  add(b, kInfoTs, 8, 8);
  add(b, kData, 40, 40);
  add(b, kStats, stats_length, stats_body);
  return b;
}

std::string why(const Bytes& b) {
  return std::string(rtps_drop_reason(b.data(), b.size()));
}
bool drops(const Bytes& b) {
  return !why(b).empty();
}

// A GAP: readerId, writerId, gapStart, the set's base, numBits 0 (little endian).
Bytes gap(std::int64_t start, std::int64_t base) {
  Bytes b = header();
  add(b, 0x08, 28, 0);
  auto put_sn = [&](std::int64_t sn) {
    const auto high = static_cast<std::uint32_t>(static_cast<std::uint64_t>(sn) >> 32);
    const auto low = static_cast<std::uint32_t>(static_cast<std::uint64_t>(sn) & 0xFFFFFFFFu);
    for (std::uint32_t w : {high, low}) {
      for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(w >> (8 * k)));
    }
  };
  b.resize(b.size() + 8, 0x00);  // reader and writer ids
  put_sn(start);
  put_sn(base);
  b.resize(b.size() + 4, 0x00);  // numBits
  return b;
}

TEST(RtpsGuard, PassesWhatFastDdsSendsAndWhatItParsesSafely) {
  EXPECT_FALSE(drops(fastdds_like()));
  Bytes big_endian = header();
  add(big_endian, kData, 40, 40, false);
  add(big_endian, kStats, 56, 56, false);
  EXPECT_FALSE(drops(big_endian));
  Bytes no_stats = header();
  add(no_stats, kInfoTs, 8, 8);
  add(no_stats, kData, 40, 40);
  EXPECT_FALSE(drops(no_stats));
  // Not RTPS, too short, or another vendor's: Fast DDS does not read a statistics submessage.
  EXPECT_FALSE(drops(Bytes(40, 0xAB)));
  const Bytes whole = fastdds_like();
  EXPECT_FALSE(drops(Bytes(whole.begin(), whole.begin() + 12)));
  Bytes cyclone = header(0x10);
  add(cyclone, kStats, 52, 52);
  EXPECT_FALSE(drops(cyclone));
  EXPECT_FALSE(drops(Bytes{}));
}

TEST(RtpsGuard, DropsAStatisticsSubmessageThatIsNotTheLastOrHasAnotherLength) {
  EXPECT_EQ(why(fastdds_like(52, 52)), "statistics");  // a wrong length
  EXPECT_TRUE(drops(fastdds_like(56, 60)));            // right length, not at the end
  Bytes first = header();
  add(first, kStats, 56, 56);
  add(first, kPad, 4, 4);
  EXPECT_TRUE(drops(first));
  Bytes cut = fastdds_like();
  cut.erase(cut.end() - 4, cut.end());  // the datagram ends inside it
  EXPECT_TRUE(drops(cut));
}

TEST(RtpsGuard, DropsAGapOfMoreThanAMillionSamplesFromAnyVendor) {
  EXPECT_FALSE(drops(gap(1, 2)));
  EXPECT_FALSE(drops(gap(5, 5)));
  EXPECT_FALSE(drops(gap(1000, 1000 + kMaxGapRange)));
  EXPECT_EQ(why(gap(1000, 1001 + kMaxGapRange)), "gap");
  EXPECT_EQ(why(gap(1, std::int64_t{1} << 40)), "gap");
  EXPECT_EQ(why(gap(-(std::int64_t{1} << 62), std::int64_t{1} << 62)), "gap");
  Bytes cyclone = gap(1, std::int64_t{1} << 33);
  cyclone[7] = 0x10;
  EXPECT_EQ(why(cyclone), "gap");
  // A base below the start is no range: Fast DDS visits nothing.
  EXPECT_FALSE(drops(gap(std::int64_t{1} << 40, 1)));
}

TEST(RtpsGuard, ReachesTheStatisticsSubmessageOnEveryWalkOfTheReceivers) {
  // A length that is not a multiple of 4: the plain walk lands right after the data, on a forged
  // statistics header (52 bytes), the aligned one 3 bytes later, inside it.
  Bytes unaligned = header();
  add(unaligned, kData, 41, 41);
  unaligned.insert(unaligned.end(), {kStats, 0x01, 52, 0x00});
  unaligned.resize(unaligned.size() + 70, 0x00);
  EXPECT_TRUE(drops(unaligned));
  // A zero length ("to the end"): one receiver stops, another reads on into a bad one.
  Bytes zero = header();
  add(zero, kData, 0, 0);
  add(zero, kStats, 52, 52);
  EXPECT_TRUE(drops(zero));
}

// --- sequence numbers far ahead ----------------------------------------------------------------

void put_u32(Bytes& b, std::uint32_t w) {
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>(w >> (8 * k)));
}
void put_sn(Bytes& b, std::int64_t sn) {
  put_u32(b, static_cast<std::uint32_t>(static_cast<std::uint64_t>(sn) >> 32));
  put_u32(b, static_cast<std::uint32_t>(static_cast<std::uint64_t>(sn) & 0xFFFFFFFFu));
}

// A DATA of writer entity `writer` with number `sn` (little endian, 8 bytes of payload).
void add_data(Bytes& b, std::uint32_t writer, std::int64_t sn) {
  add(b, kData, 28, 0);
  put_u32(b, 0x00100000);  // extraFlags, octetsToInlineQos = 16
  put_u32(b, 0);           // readerId
  put_u32(b, writer);
  put_sn(b, sn);
  b.resize(b.size() + 8, 0x00);
}
void add_heartbeat(Bytes& b, std::uint32_t writer, std::int64_t first, std::int64_t last) {
  add(b, 0x07, 28, 0);
  put_u32(b, 0);
  put_u32(b, writer);
  put_sn(b, first);
  put_sn(b, last);
  put_u32(b, 1);  // count
}
Bytes data_of(std::uint32_t writer, std::int64_t sn) {
  Bytes b = header();
  add_data(b, writer, sn);
  return b;
}

constexpr std::uint32_t kWriter = 0x00000302, kOther = 0x00000402;

bool refuses(SequenceGuard& g, const Bytes& b) {
  return g.refuses(b.data(), b.size(), 0);
}

TEST(SequenceGuard, AStreamPassesANumberFarAheadOfItIsRefusedTheStreamGoesOn) {
  SequenceGuard g;
  for (std::int64_t sn = 100; sn < 200; ++sn) ASSERT_FALSE(refuses(g, data_of(kWriter, sn)));
  EXPECT_FALSE(refuses(g, data_of(kWriter, 199 + kMaxSequenceJump)));        // samples not heard
  EXPECT_TRUE(refuses(g, data_of(kWriter, 455 + (std::int64_t{1} << 20))));  // a flipped bit
  EXPECT_TRUE(refuses(g, data_of(kWriter, std::int64_t{1} << 40)));
  EXPECT_FALSE(refuses(g, data_of(kWriter, 456)));
  EXPECT_FALSE(refuses(g, data_of(kWriter, 300)));  // old ones are the readers' to drop
  // Another writer of the same participant, a writer of another participant: streams of their own.
  EXPECT_FALSE(refuses(g, data_of(kOther, 5000)));
  Bytes other_participant = data_of(kWriter, 5000);
  other_participant[8] ^= 0xFF;  // another GUID prefix
  EXPECT_FALSE(refuses(g, other_participant));
  EXPECT_TRUE(refuses(g, data_of(kOther, 90000)));
}

TEST(SequenceGuard, AWriterHeardAgainAfterALongCutIsFollowedAfterFiveDatagrams) {
  SequenceGuard g;
  EXPECT_FALSE(refuses(g, data_of(kWriter, 1000)));
  for (int k = 1; k < kFollowAfter; ++k) {
    EXPECT_TRUE(refuses(g, data_of(kWriter, 31000 + k))) << k;
  }
  EXPECT_FALSE(refuses(g, data_of(kWriter, 31000 + kFollowAfter)));
  EXPECT_FALSE(refuses(g, data_of(kWriter, 31001 + kFollowAfter)));
  // A run that does not hold together (each far from the one before) is never followed.
  EXPECT_FALSE(refuses(g, data_of(kOther, 1)));
  for (int k = 1; k <= 3 * kFollowAfter; ++k) {
    EXPECT_TRUE(refuses(g, data_of(kOther, std::int64_t{k} << 30))) << k;
  }
}

TEST(SequenceGuard, AHeartbeatIsJudgedByItsFirstNumberAndAFirstOneStartsAtItsLast) {
  SequenceGuard g;
  Bytes hb = header();
  add_heartbeat(hb, kWriter, 58977, 60000);  // a writer with 60000 written, 1024 kept
  EXPECT_FALSE(refuses(g, hb));
  EXPECT_FALSE(refuses(g, data_of(kWriter, 60001)));
  Bytes ahead_last = header();
  add_heartbeat(ahead_last, kWriter, 58977, std::int64_t{1} << 40);
  EXPECT_FALSE(refuses(g, ahead_last));  // readers only ask for what is missing
  EXPECT_FALSE(refuses(g, data_of(kWriter, 60002)));
  Bytes ahead_first = header();
  add_heartbeat(ahead_first, kWriter, std::int64_t{1} << 40, std::int64_t{1} << 40);
  EXPECT_TRUE(refuses(g, ahead_first));  // readers would give up every real sample below it
  // A GAP that ends far ahead is refused too; one within the stream is not (gap() is of entity 0).
  EXPECT_FALSE(refuses(g, data_of(0, 60003)));
  EXPECT_FALSE(refuses(g, gap(60000, 60004)));
  EXPECT_TRUE(refuses(g, gap(60003, std::int64_t{1} << 30)));
}

TEST(SequenceGuard, InfoSourceNamesTheWriterOfWhatFollows) {
  SequenceGuard g;
  EXPECT_FALSE(refuses(g, data_of(kWriter, 10)));
  // INFO_SRC: unused, version, vendor, then another participant's GUID prefix.
  Bytes b = header();
  add(b, 0x0C, 20, 0);
  put_u32(b, 0);
  put_u32(b, 0x0F010302);
  for (int i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(0x70 + i));
  add_data(b, kWriter, std::int64_t{1} << 30);
  EXPECT_FALSE(refuses(g, b));  // a writer not heard before
  EXPECT_FALSE(refuses(g, data_of(kWriter, 11)));
}

TEST(SequenceGuard, KeepsFollowingItsWritersWhenManyForgedOnesAreSeen) {
  SequenceGuard g;
  EXPECT_FALSE(refuses(g, data_of(kWriter, 10)));
  for (std::uint32_t w = 0; w < 2 * kMaxTrackedWriters; ++w) {
    EXPECT_FALSE(refuses(g, data_of(0x10000000 + w, 1)));
  }
  EXPECT_TRUE(refuses(g, data_of(kWriter, std::int64_t{1} << 30)));
}

// --- a real Fast DDS participant --------------------------------------------------------------

TEST(RtpsGuard, AFastDdsParticipantSentDatagramsThatWouldAbortItFliesOn) {
  ParticipantConfig config;
  config.vendor = Vendor::fastdds;
  config.domain = 157;
  auto participant = Participant::create(config);
  std::atomic<std::uint64_t> last{0};
  auto reader = participant->reader<msg::Measurement>(
      TopicId::measurement, {.on_data = [&](const msg::Measurement& m) { last.store(m.seq); }});
  auto writer = participant->writer<msg::Measurement>(TopicId::measurement);
  ASSERT_TRUE(writer->wait_for_match(10s));
  msg::Measurement m{};
  for (m.seq = 1; m.seq <= 20 && last.load() == 0; ++m.seq) {
    writer->write(m);
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GT(last.load(), 0u) << "the reader never received a sample";

  const std::set<int> ports = test::udp_ports_of(getpid());
  ASSERT_FALSE(ports.empty());
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  const std::vector<Bytes> bad = {fastdds_like(52, 52), fastdds_like(56, 60),
                                  gap(1, std::int64_t{1} << 40)};
  for (int port : ports) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    for (const Bytes& b : bad) {
      ::sendto(fd, b.data(), b.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    }
  }
  ::close(fd);
  std::printf(
      "sent %zu datagrams that would abort Fast DDS 2.9 or tie up its receive thread to "
      "%zu ports of this process\n",
      bad.size() * ports.size(), ports.size());
  std::this_thread::sleep_for(200ms);  // this process would have died here without the check

  const std::uint64_t before = m.seq;
  for (int i = 0; i < 50 && last.load() < before; ++i, ++m.seq) {
    writer->write(m);
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_GE(last.load(), before) << "samples stopped after the datagrams";
}

}  // namespace
