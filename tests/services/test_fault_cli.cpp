// amsys-fault: argument checks and messages in-process, then the executable against nothing, and
// against a fake plant in this process for every pairing of vendors.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "../transport/process.hpp"
#include "amsys/transport/message_json.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/errors.hpp"
#include "fault_cli.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

// Domains 216-223 belong to these tests (transport tests use 100-199, test_record 224-227).
constexpr int kDomainBadValues = 216;  // + vendor index
constexpr int kDomainNoPlant = 218;
constexpr int kDomainFakePlant = 219;  // + pairing index (4)
constexpr int kDomainStatus = 223;

fault::InjectArgs inject(const std::string& actuator, const std::string& loss) {
  fault::InjectArgs a;
  a.actuator = actuator;
  a.loss = loss;
  return a;
}

TEST(FaultCli, InjectCarriesWhatTheFlagsSayInNanoseconds) {
  fault::InjectArgs a = inject("rotor2", "0.3");
  a.at = "12.5";
  a.ramp = "1.25";
  a.duration = "2";
  a.drag_ratio_gain = "1.5";
  const msg::FaultCommand c = fault::build_inject(a, 77);
  EXPECT_EQ(c.command_id, 77u);
  EXPECT_EQ(c.action, static_cast<std::uint8_t>(msg::FaultAction::inject));
  EXPECT_EQ(c.actuator, 1);
  EXPECT_DOUBLE_EQ(c.loss, 0.3);
  EXPECT_DOUBLE_EQ(c.drag_ratio_gain, 1.5);
  EXPECT_EQ(c.at_ns, 12'500'000'000LL);
  EXPECT_EQ(c.ramp_ns, 1'250'000'000LL);
  EXPECT_EQ(c.duration_ns, 2'000'000'000LL);

  const msg::FaultCommand now = fault::build_inject(inject("joint2", "1"), 5);
  EXPECT_EQ(now.actuator, 5);
  EXPECT_EQ(now.at_ns, -1) << "no --at means at once";
  EXPECT_EQ(now.ramp_ns, 0);
  EXPECT_EQ(now.duration_ns, 0);
  EXPECT_DOUBLE_EQ(now.drag_ratio_gain, 1.0);
}

TEST(FaultCli, RefusesOutOfRangeUnknownAndMalformedValues) {
  auto refused = [](fault::InjectArgs a) {
    EXPECT_THROW(fault::build_inject(a, 1), UsageError)
        << a.actuator << " loss " << a.loss << " at " << a.at.value_or("-");
  };
  refused(inject("rotor2", "1.5"));
  refused(inject("rotor2", "-0.1"));
  refused(inject("rotor2", "abc"));
  refused(inject("rotor2", "nan"));
  refused(inject("rotor2", "0.3x"));
  refused(inject("rotor7", "0.3"));
  refused(inject("Rotor2", "0.3"));
  refused(inject("", "0.3"));
  for (const char* at : {"12s", "-1", "inf", "", "1e300"}) {
    fault::InjectArgs a = inject("rotor2", "0.3");
    a.at = at;
    refused(a);
  }
  fault::InjectArgs ramp = inject("rotor1", "0.2");
  ramp.ramp = "-0.5";
  refused(ramp);
  fault::InjectArgs duration = inject("rotor1", "0.2");
  duration.duration = "forever";
  refused(duration);
  fault::InjectArgs gain = inject("rotor1", "0.2");
  gain.drag_ratio_gain = "0";
  refused(gain);
  fault::InjectArgs servo_gain = inject("joint1", "0.2");
  servo_gain.drag_ratio_gain = "2";
  refused(servo_gain);

  EXPECT_THROW(fault::build_payload({.attach_kg = "0", .release = false}, 1), UsageError);
  EXPECT_THROW(fault::build_payload({.attach_kg = "1.5", .release = false}, 1), UsageError);
  EXPECT_THROW(fault::build_payload({.attach_kg = "0.1", .release = true}, 1), UsageError);
  EXPECT_THROW(fault::build_payload({.attach_kg = std::nullopt, .release = false}, 1), UsageError);
  EXPECT_THROW(fault::build_clear({.actuator = std::nullopt, .all = false}, 1), UsageError);
  EXPECT_THROW(fault::build_clear({.actuator = "rotor1", .all = true}, 1), UsageError);
  EXPECT_THROW(fault::build_clear({.actuator = "rotor9", .all = false}, 1), UsageError);
  EXPECT_THROW(fault::parse_timeout("0"), UsageError);
  EXPECT_THROW(fault::parse_timeout("soon"), UsageError);
}

TEST(FaultCli, ClearAndPayloadUseTheActionCodesOfTheMessages) {
  const msg::FaultCommand one = fault::build_clear({.actuator = "joint1", .all = false}, 9);
  EXPECT_EQ(one.action, static_cast<std::uint8_t>(msg::FaultAction::clear));
  EXPECT_EQ(one.actuator, 4);
  EXPECT_EQ(one.command_id, 9u);
  const msg::FaultCommand all = fault::build_clear({.actuator = std::nullopt, .all = true}, 10);
  EXPECT_EQ(all.action, static_cast<std::uint8_t>(msg::FaultAction::clear_all));
  const msg::PayloadEvent attach =
      fault::build_payload({.attach_kg = "0.15", .release = false}, 11);
  EXPECT_EQ(attach.action, static_cast<std::uint8_t>(msg::PayloadAction::attach));
  EXPECT_DOUBLE_EQ(attach.mass_kg, 0.15);
  EXPECT_EQ(attach.at_ns, -1);
  const msg::PayloadEvent release =
      fault::build_payload({.attach_kg = std::nullopt, .release = true}, 12);
  EXPECT_EQ(release.action, static_cast<std::uint8_t>(msg::PayloadAction::release));
}

TEST(FaultCli, CommandIdsAreNonZeroAndDiffer) {
  std::set<std::uint32_t> ids;
  for (int i = 0; i < 200; ++i) {
    const std::uint32_t id = fault::random_command_id();
    EXPECT_NE(id, 0u);
    ids.insert(id);
  }
  EXPECT_GT(ids.size(), 190u);
}

msg::PlantFaultState nominal_state() {
  msg::PlantFaultState s{};
  s.thrust_efficiency = {1, 1, 1, 1};
  s.drag_ratio_gain = {1, 1, 1, 1};
  s.torque_efficiency = {1, 1};
  return s;
}

TEST(FaultCli, ConfirmationSaysWhatThePlantApplied) {
  msg::PlantFaultState s = nominal_state();
  s.thrust_efficiency[1] = 0.7;
  s.stamp_ns = 12'345'000'000LL;
  const msg::FaultCommand c = fault::build_inject(inject("rotor2", "0.3"), 3);
  EXPECT_EQ(fault::describe_confirmation(c, s),
            "plant applied: rotor2 thrust efficiency 0.70 (loss 0.30) at t=12.345 s");

  fault::InjectArgs later = inject("joint1", "0.4");
  later.at = "20";
  EXPECT_EQ(fault::describe_confirmation(fault::build_inject(later, 4), s),
            "scheduled: joint1 loss 0.40 at t=20.000 s (plant time now 12.345 s)");

  msg::PlantFaultState p = nominal_state();
  p.payload_attached = true;
  p.payload_mass_kg = 0.15;
  const msg::PayloadEvent e = fault::build_payload({.attach_kg = "0.15", .release = false}, 5);
  EXPECT_EQ(fault::describe_confirmation(e, p),
            "plant applied: payload attached, 0.150 kg at t=0.000 s");
}

TEST(FaultCli, StatusNamesEveryActuatorAndCounter) {
  msg::PlantFaultState s = nominal_state();
  s.torque_efficiency[1] = 0.25;
  s.failsafe = 2;
  s.refused_commands = 7;
  const std::string text = fault::describe_state(s);
  for (const char* want : {"rotor1", "rotor4", "joint2  torque efficiency 0.250", "safe descent",
                           "refused commands: 7", "payload: none"}) {
    EXPECT_NE(text.find(want), std::string::npos) << want << " not in:\n" << text;
  }
}

// A plant reduced to its fault interface: applies a fault command's loss and echoes its id.
class FakePlant {
 public:
  FakePlant(Vendor vendor, int domain) {
    ParticipantConfig config;
    config.vendor = vendor;
    config.domain = domain;
    config.name = "fake-plant";
    participant_ = Participant::create(config);
    state_ = nominal_state();
    state_.stamp_ns = 12'345'000'000LL;
    writer_ = participant_->writer<msg::PlantFaultState>(TopicId::plant_fault_state);
    writer_->write(state_);
    reader_ = participant_->reader<msg::FaultCommand>(
        TopicId::fault_command, {.on_data = [this](const msg::FaultCommand& c) {
          std::lock_guard lock(mutex_);
          received_.push_back(c);
          if (c.action == 0 && c.actuator < 4) state_.thrust_efficiency[c.actuator] = 1.0 - c.loss;
          state_.last_command_id = c.command_id;
          ++state_.seq;
          writer_->write(state_);
        }});
  }
  std::vector<msg::FaultCommand> received() {
    std::lock_guard lock(mutex_);
    return received_;
  }

 private:
  std::unique_ptr<Participant> participant_;
  std::mutex mutex_;
  msg::PlantFaultState state_;
  std::vector<msg::FaultCommand> received_;
  std::unique_ptr<Writer<msg::PlantFaultState>> writer_;
  std::unique_ptr<Reader<msg::FaultCommand>> reader_;
};

std::string fault_cmd(Vendor vendor, int domain, const std::string& args) {
  return test::bin("amsys-fault") + " --dds " + std::string(vendor_name(vendor)) + " --domain " +
         std::to_string(domain) + " " + args;
}

const Vendor kVendors[] = {Vendor::fastdds, Vendor::cyclonedds};

class FaultBadValues : public ::testing::TestWithParam<int> {};

TEST_P(FaultBadValues, ExitTwoWithOneLineAndNothingPublished) {
  const Vendor listener = kVendors[GetParam()];
  const int domain = kDomainBadValues + GetParam();
  FakePlant plant(listener, domain);
  std::atomic<int> payloads{0};
  ParticipantConfig config;
  config.vendor = listener;
  config.domain = domain;
  auto p = Participant::create(config);
  auto payload_reader = p->reader<msg::PayloadEvent>(
      TopicId::payload_event, {.on_data = [&](const msg::PayloadEvent&) { ++payloads; }});

  const char* bad[] = {"inject --actuator rotor2 --loss 1.5", "inject --actuator rotor7 --loss 0.3",
                       "inject --actuator rotor2 --loss 0.3 --at 12s",
                       "inject --actuator rotor2 --loss 0.3 --at nan", "payload --attach 3"};
  for (const Vendor cli : kVendors) {
    for (const char* args : bad) {
      const auto r = test::run(fault_cmd(cli, domain, std::string("--timeout 10 ") + args));
      EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << ": " << r.out;
      EXPECT_NE(r.out.find("amsys-fault: error: "), std::string::npos) << r.out;
    }
  }
  // The listener works: a valid command that follows is the first and only sample it sees.
  const auto ok = test::run(fault_cmd(kVendors[1 - GetParam()], domain,
                                      "--timeout 15 inject --actuator rotor3 --loss 0.1"));
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  const auto got = plant.received();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].actuator, 2);
  EXPECT_DOUBLE_EQ(got[0].loss, 0.1);
  EXPECT_EQ(payloads.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(ListenerVendor, FaultBadValues, ::testing::Range(0, 2),
                         [](const auto& info) {
                           return std::string(vendor_name(kVendors[info.param]));
                         });

TEST(FaultProcess, NoPlantExitsOneNamingTheDomainWithinTheTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = test::run(fault_cmd(Vendor::cyclonedds, kDomainNoPlant,
                                     "--timeout 1.5 inject --actuator rotor2 --loss 0.3"));
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("no plant on domain " + std::to_string(kDomainNoPlant)), std::string::npos)
      << r.out;
  EXPECT_GE(elapsed, 1.4);
  EXPECT_LT(elapsed, 5.0);
}

struct Pairing {
  Vendor cli;
  Vendor plant;
};
const Pairing kPairings[] = {{Vendor::fastdds, Vendor::fastdds},
                             {Vendor::cyclonedds, Vendor::cyclonedds},
                             {Vendor::fastdds, Vendor::cyclonedds},
                             {Vendor::cyclonedds, Vendor::fastdds}};

class FaultFakePlant : public ::testing::TestWithParam<int> {};

TEST_P(FaultFakePlant, Rotor2LossIsConfirmedWithTheAppliedEfficiency) {
  const Pairing pair = kPairings[GetParam()];
  const int domain = kDomainFakePlant + GetParam();
  FakePlant plant(pair.plant, domain);
  const auto r =
      test::run(fault_cmd(pair.cli, domain, "--timeout 15 inject --actuator rotor2 --loss 0.3"));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("plant applied: rotor2 thrust efficiency 0.70 (loss 0.30) at t=12.345 s"),
            std::string::npos)
      << r.out;
  const auto got = plant.received();
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].action, static_cast<std::uint8_t>(msg::FaultAction::inject));
  EXPECT_EQ(got[0].actuator, 1);
  EXPECT_DOUBLE_EQ(got[0].loss, 0.3);
  EXPECT_EQ(got[0].at_ns, -1);
  EXPECT_NE(got[0].command_id, 0u);
}

INSTANTIATE_TEST_SUITE_P(AllVendorPairings, FaultFakePlant, ::testing::Range(0, 4),
                         [](const auto& info) {
                           const Pairing p = kPairings[info.param];
                           return "cli_" + std::string(vendor_name(p.cli)) + "_plant_" +
                                  std::string(vendor_name(p.plant));
                         });

TEST(FaultProcess, StatusPrintsThePlantStateAsJson) {
  FakePlant plant(Vendor::fastdds, kDomainStatus);
  const auto r =
      test::run(fault_cmd(Vendor::cyclonedds, kDomainStatus, "--timeout 15 status --json"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const msg::PlantFaultState s = from_json<msg::PlantFaultState>(nlohmann::json::parse(r.out));
  msg::PlantFaultState want = nominal_state();
  want.stamp_ns = 12'345'000'000LL;
  EXPECT_EQ(s, want);
}

}  // namespace
