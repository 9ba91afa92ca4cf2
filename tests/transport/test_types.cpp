// The topic table, the IDL and both vendors' generated type names agree.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "amsys/transport/message_json.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/errors.hpp"
#include "fill.hpp"

using namespace amsys;
using namespace amsys::transport;

TEST(TransportTypes, TopicTableIsIndexedByTopicIdAndNamesAreUnique) {
  const auto topics = all_topics();
  for (std::size_t i = 0; i < topics.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(topics[i].id), i);
    for (std::size_t j = i + 1; j < topics.size(); ++j) EXPECT_NE(topics[i].name, topics[j].name);
    EXPECT_EQ(find_topic(topics[i].name), topics[i].id);
  }
  EXPECT_EQ(find_topic("measurement"), TopicId::measurement);
  EXPECT_FALSE(find_topic("no_such_topic").has_value());
}

TEST(TransportTypes, VendorTypeNamesMatchEachOtherAndTheIdl) {
  for (const TopicSpec& t : all_topics()) {
    const std::string idl_name = msg::visit_kind(
        t.kind, []<class T>() { return std::string(msg::MessageTraits<T>::idl_name); });
    EXPECT_EQ(detail::fastdds_type_name(t.kind), idl_name) << t.name;
    EXPECT_EQ(detail::cyclonedds_type_name(t.kind), idl_name) << t.name;
  }
}

TEST(TransportTypes, EveryIdlStructIsExplicitlyFinal) {
  std::ifstream in(std::string(AMSYS_SOURCE_DIR) + "/idl/amsys.idl");
  ASSERT_TRUE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string idl = ss.str();
  const std::regex struct_re(R"((@\w+\s+)?struct\s+(\w+)\s*\{)");
  int structs = 0;
  for (auto it = std::sregex_iterator(idl.begin(), idl.end(), struct_re);
       it != std::sregex_iterator(); ++it) {
    ++structs;
    EXPECT_EQ((*it)[1].str().substr(0, 6), "@final") << "struct " << (*it)[2] << " is not @final";
  }
  // One IDL struct per message type of messages.hpp.
  EXPECT_EQ(structs, static_cast<int>(all_topics().size()));
  EXPECT_EQ(idl.find("@appendable"), std::string::npos);
  EXPECT_EQ(idl.find("@mutable"), std::string::npos);
}

TEST(TransportTypes, JsonRoundTripKeepsEveryFieldOfEveryType) {
  for (const TopicSpec& t : all_topics()) {
    msg::visit_kind(t.kind, [&]<class T>() {
      const T sent = test::filled<T>();
      EXPECT_EQ(from_json<T>(to_json(sent)), sent) << t.name;
      EXPECT_NE(sent, T{});
    });
  }
}

TEST(TransportTypes, JsonRefusesUnknownFieldsWrongTypesAndLengths) {
  EXPECT_THROW(from_json<msg::Measurement>(nlohmann::json::parse(R"({"sq": 1})")),
               MessageJsonError);
  EXPECT_THROW(from_json<msg::Measurement>(nlohmann::json::parse(R"({"q": [1, 2]})")),
               MessageJsonError);
  EXPECT_THROW(from_json<msg::Measurement>(nlohmann::json::parse(R"({"seq": -1})")),
               MessageJsonError);
  EXPECT_THROW(from_json<msg::Measurement>(nlohmann::json::parse(R"({"seq": "x"})")),
               MessageJsonError);
  const auto m = from_json<msg::Measurement>(nlohmann::json::parse(R"({"seq": 4})"));
  EXPECT_EQ(m.seq, 4u);
  EXPECT_EQ(m.q[3], 0.0);  // fields not given are zero
}

TEST(TransportTypes, VendorAndDomainFlagsAreChecked) {
  EXPECT_EQ(parse_vendor("cyclonedds"), Vendor::cyclonedds);
  EXPECT_EQ(parse_vendor("fastdds"), Vendor::fastdds);
  EXPECT_THROW(parse_vendor("opendds"), UsageError);
  EXPECT_THROW(make_participant_config("fastdds", 233, "", "t"), UsageError);
  EXPECT_THROW(make_participant_config("fastdds", -1, "", "t"), UsageError);
  EXPECT_EQ(make_participant_config("cyclonedds", 232, "", "t").vendor, Vendor::cyclonedds);
}
