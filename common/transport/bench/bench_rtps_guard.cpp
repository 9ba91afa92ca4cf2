// What the check of received datagrams in front of Fast DDS costs per datagram
// (docs/benchmarks.md, "Transport"): a datagram like the loop's, INFO_TS + DATA of a 200-byte
// sample + Fast DDS's statistics submessage, through rtps_drop_reason and SequenceGuard::refuses,
// with the writer's number going up by one each time as in a real stream.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "amsys/transport/rtps_guard.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

void add(Bytes& b, std::uint8_t id, std::uint16_t length) {
  b.insert(b.end(), {id, 0x01, static_cast<std::uint8_t>(length & 0xFF),
                     static_cast<std::uint8_t>(length >> 8)});
}

Bytes loop_like() {
  Bytes b = {'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0F};
  for (int i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(0x10 + i));
  add(b, 0x09, 8);  // INFO_TS
  b.resize(b.size() + 8, 0);
  add(b, 0x15, 20 + 4 + 200);  // DATA: ids, number, then the serialized sample
  b.insert(b.end(), {0x00, 0x00, 0x10, 0x00});
  b.resize(b.size() + 4, 0);                    // readerId
  b.insert(b.end(), {0x00, 0x00, 0x03, 0x02});  // writerId
  b.resize(b.size() + 8 + 4 + 200, 0);          // number (set below), encapsulation, sample
  add(b, 0x80, 56);
  b.resize(b.size() + 56, 0);
  return b;
}

void BM_GuardOneDatagram(benchmark::State& state) {
  Bytes b = loop_like();
  const std::size_t sn_low = 20 + 12 + 4 + 16;  // INFO_TS, DATA header, ids: the low word
  amsys::transport::SequenceGuard guard;
  std::uint32_t sn = 1;
  std::int64_t now = 0;
  for (auto _ : state) {
    for (int k = 0; k < 4; ++k) b[sn_low + k] = static_cast<std::uint8_t>(sn >> (8 * k));
    ++sn;
    now += 1'000'000;
    const bool dropped = !amsys::transport::rtps_drop_reason(b.data(), b.size()).empty() ||
                         guard.refuses(b.data(), b.size(), now);
    benchmark::DoNotOptimize(dropped);
  }
}
BENCHMARK(BM_GuardOneDatagram);

}  // namespace

BENCHMARK_MAIN();
