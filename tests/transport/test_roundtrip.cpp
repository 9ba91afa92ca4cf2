// Every topic type crosses between two processes with every field intact, for all four vendor
// directions. Passes only on samples received and compared, never on endpoints matched.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "amsys/transport/message_json.hpp"
#include "amsys/transport/transport.hpp"
#include "directions.hpp"
#include "fill.hpp"
#include "process.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

using test::Direction;
using test::kDirections;

class RoundTrip : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(RoundTrip, EveryFieldArrivesInTheOtherProcess) {
  const auto [topic_index, direction_index] = GetParam();
  const TopicSpec& topic = all_topics()[topic_index];
  const Direction dir = kDirections[direction_index];
  const int domain = 100 + topic_index * 4 + direction_index;
  const std::string out = ::testing::TempDir() + "roundtrip_" + std::to_string(domain) + ".json";

  test::Child echo({test::bin("amsys-topic"), "echo", std::string(topic.name), "--json", "--count",
                    "1", "--timeout", "20", "--dds", std::string(vendor_name(dir.reader)),
                    "--domain", std::to_string(domain)},
                   out);
  ParticipantConfig config;
  config.vendor = dir.writer;
  config.domain = domain;
  auto participant = Participant::create(config);

  msg::visit_kind(topic.kind, [&]<class T>() {
    const T sent = test::filled<T>(topic_index + 1);
    auto writer = participant->writer<T>(topic.id);
    // Best-effort topics may drop the first samples while discovery completes: keep sending
    // until the echo process has its sample and exits.
    int status = -1;
    for (int i = 0; i < 300; ++i) {
      writer->write(sent);
      std::this_thread::sleep_for(50ms);
      if (waitpid(echo.pid(), &status, WNOHANG) == echo.pid()) break;
    }
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "echo on " << vendor_name(dir.reader) << " did not receive " << topic.name;
    std::ifstream in(out);
    std::string line;
    ASSERT_TRUE(std::getline(in, line)) << "no output from echo";
    const T received = from_json<T>(nlohmann::json::parse(line));
    EXPECT_EQ(received, sent) << topic.name << ": " << line;
  });
}

std::string case_name(const ::testing::TestParamInfo<RoundTrip::ParamType>& info) {
  const auto [t, d] = info.param;
  std::string name(all_topics()[t].name.substr(6));
  return name + "_" + test::direction_name(kDirections[d]);
}

INSTANTIATE_TEST_SUITE_P(AllTopicsAllDirections, RoundTrip,
                         ::testing::Combine(::testing::Range(0, 14), ::testing::Range(0, 4)),
                         case_name);

}  // namespace
