// DDS Security (docs/security.md): the keystore tool, the checks of a bad keystore, the GUID order
// that makes cross-vendor handshakes work, and what an intruder on the domain can do: nothing.
// Real vendors, real processes, loopback. Domains 101-111 belong to these tests.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../transport/process.hpp"
#include "amsys/transport/security.hpp"
#include "amsys/transport/transport.hpp"

using namespace amsys;
using namespace amsys::transport;
using namespace std::chrono_literals;

namespace {

constexpr int kDomainBadKeystore = 101;
constexpr int kDomainGuids = 102;         // + vendor index
constexpr int kDomainIntruder = 104;      // + pairing index (4)
constexpr int kDomainNoPermission = 108;  // + vendor index
constexpr int kDomainReadOnly = 110;      // + vendor index

const char* const kIdentities[] = {"plant",      "estimator", "planner", "controller",
                                   "supervisor", "operator",  "observer"};

std::string policy() {
  return std::string(AMSYS_SOURCE_DIR) + "/deploy/security/policy.yaml";
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "amsys-security-" + name;
  test::run("rm -rf " + dir + " && mkdir -p " + dir);
  return dir;
}

// A keystore made by the tool; `extra`: more flags.
std::string make_keystore(const std::string& name, const std::string& extra = "") {
  const std::string dir = fresh_dir(name) + "/keystore";
  const auto r = test::run(test::bin("amsys-security") + " --policy " + policy() + " --keystore " +
                           dir + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

unsigned mode_of(const std::string& path) {
  struct stat st {};
  ::stat(path.c_str(), &st);
  return st.st_mode & 0777;
}

std::string vendor_text(Vendor v) {
  return std::string(vendor_name(v));
}

ParticipantConfig secure_config(Vendor v, int domain, const std::string& keystore,
                                const std::string& identity) {
  ParticipantConfig c;
  c.vendor = v;
  c.domain = domain;
  c.name = "test-" + identity;
  c.security = {keystore, identity};
  return c;
}

// The plant's fault state as a secure operator reads it with amsys-fault status.
nlohmann::json plant_state(Vendor v, int domain, const std::string& keystore) {
  const auto r =
      test::run(test::bin("amsys-fault") + " status --json --timeout 10 --dds " + vendor_text(v) +
                " --domain " + std::to_string(domain) + " --security " + keystore);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::istringstream lines(r.out);
  std::string json;  // the one JSON line among the log lines
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] == '{') json = line;
  return nlohmann::json::parse(json, nullptr, false);
}

// ---- the keystore tool ------------------------------------------------------------------------

TEST(SecurityKeystore, MakesEveryIdentityPerVendorWithPrivateKeysReadableByTheOwnerOnly) {
  const std::string ks = make_keystore("modes");
  EXPECT_EQ(mode_of(ks + "/private/identity_ca.key"), 0600u);
  EXPECT_EQ(mode_of(ks + "/private/permissions_ca.key"), 0600u);
  for (const char* id : kIdentities) {
    for (Vendor v : {Vendor::fastdds, Vendor::cyclonedds}) {
      const std::string dir = identity_folder(ks, id, v);
      EXPECT_EQ(mode_of(dir + "/key.pem"), 0600u) << dir;
      // Each one passes the checks every participant makes before it starts.
      EXPECT_NO_THROW(check_keystore({ks, id}, v, kDomainBadKeystore)) << dir;
    }
  }
  // The governance the vendors read: nobody unauthenticated, the loop encrypted.
  const std::string governance = read_file(ks + "/governance.xml");
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(governance.find("<topic_expression>amsys/actuator_command</topic_expression>"),
            std::string::npos);
  // Only the controller may write actuator commands.
  for (const char* id : kIdentities) {
    const std::string perms =
        read_file(identity_folder(ks, id, Vendor::fastdds) + "/permissions.xml");
    const auto publish = perms.find("<publish>");
    const bool writes_command = publish != std::string::npos &&
                                perms.find("<topic>amsys/actuator_command</topic>", publish) <
                                    perms.find("</publish>", publish);
    EXPECT_EQ(writes_command, std::string(id) == "controller") << id;
  }
}

TEST(SecurityKeystore, RunningAgainChangesNothingAndRotateRenewsOneIdentity) {
  const std::string ks = make_keystore("idempotent");
  const std::string plant = identity_folder(ks, "plant", Vendor::fastdds);
  const std::string ctrl = identity_folder(ks, "controller", Vendor::cyclonedds);
  const std::string plant_cert = read_file(plant + "/cert.pem");
  const std::string plant_perm = read_file(plant + "/permissions.p7s");
  const std::string ctrl_key = read_file(ctrl + "/key.pem");
  const std::string gov = read_file(ks + "/governance.p7s");
  const std::string cmd =
      test::bin("amsys-security") + " --policy " + policy() + " --keystore " + ks;
  const auto again = test::run(cmd);
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_EQ(read_file(plant + "/cert.pem"), plant_cert);
  EXPECT_EQ(read_file(plant + "/permissions.p7s"), plant_perm);
  EXPECT_EQ(read_file(ks + "/governance.p7s"), gov);
  EXPECT_NE(again.out.find("CAs kept, governance unchanged"), std::string::npos) << again.out;

  const auto rotated = test::run(cmd + " --rotate plant");
  ASSERT_EQ(rotated.exit_code, 0) << rotated.out;
  EXPECT_NE(read_file(plant + "/cert.pem"), plant_cert);
  EXPECT_EQ(read_file(ctrl + "/key.pem"), ctrl_key) << "another identity changed";
  EXPECT_NO_THROW(check_keystore({ks, "plant"}, Vendor::fastdds, kDomainBadKeystore));
}

TEST(SecurityKeystore, RefusesToOverwriteHalfAnIdentityWithoutForce) {
  const std::string ks = make_keystore("half");
  const std::string key = identity_folder(ks, "plant", Vendor::cyclonedds) + "/key.pem";
  test::run("rm " + key);
  const std::string cmd =
      test::bin("amsys-security") + " --policy " + policy() + " --keystore " + ks;
  const auto refused = test::run(cmd);
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  EXPECT_NE(refused.out.find(key + ": missing"), std::string::npos) << refused.out;
  const auto forced = test::run(cmd + " --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.out;
  EXPECT_EQ(mode_of(key), 0600u);
}

// ---- a bad keystore: exit 2, one line naming the file ----------------------------------------

class SecurityBadKeystore : public ::testing::TestWithParam<Vendor> {
 protected:
  // amsys-topic list (the observer identity) against the keystore; one line on stderr.
  test::CommandResult list(const std::string& keystore) {
    return test::run(test::bin("amsys-topic") + " list --wait 0.1 --dds " +
                     vendor_text(GetParam()) + " --domain " + std::to_string(kDomainBadKeystore) +
                     " --security " + keystore);
  }
  void expect_refused(const std::string& keystore, const std::string& file,
                      const std::string& reason) {
    const auto r = list(keystore);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find(file + ": " + reason), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  }
};

TEST_P(SecurityBadKeystore, MissingFileIsNamed) {
  const std::string ks = make_keystore(std::string("missing-") + vendor_text(GetParam()));
  const std::string cert = identity_folder(ks, "observer", GetParam()) + "/cert.pem";
  test::run("rm " + cert);
  expect_refused(ks, cert, "missing");
  expect_refused(ks + "-nowhere", ks + "-nowhere", "no such keystore folder");
}

TEST_P(SecurityBadKeystore, ExpiredCertificateIsNamed) {
  const std::string ks = make_keystore(std::string("expired-") + vendor_text(GetParam()),
                                       "--valid-from 2020-01-01 --days 30");
  expect_refused(ks, identity_folder(ks, "observer", GetParam()) + "/cert.pem",
                 "certificate expired on 2020-01-31");
}

TEST_P(SecurityBadKeystore, PermissionsForAnotherDomainAreNamed) {
  const std::string ks =
      make_keystore(std::string("domain-") + vendor_text(GetParam()), "--domains 5");
  expect_refused(ks, ks + "/governance.p7s", "governs domains 5-5, not domain 101");
}

TEST_P(SecurityBadKeystore, TamperedPermissionsAreRefused) {
  const std::string ks = make_keystore(std::string("tampered-") + vendor_text(GetParam()));
  const std::string perms = identity_folder(ks, "observer", GetParam()) + "/permissions.p7s";
  // Grant the read-only identity the actuator commands, without the permissions CA's key.
  test::run(
      "sed -i 's|<subscribe>|<publish><topics><topic>amsys/actuator_command</topic>"
      "</topics></publish><subscribe>|' " +
      perms);
  ASSERT_NE(read_file(perms).find("amsys/actuator_command</topic></topics></publish>"),
            std::string::npos);
  expect_refused(ks, perms, "signature does not verify");
  // A private key others can read is refused as well.
  const std::string ks2 = make_keystore(std::string("keymode-") + vendor_text(GetParam()));
  const std::string key = identity_folder(ks2, "observer", GetParam()) + "/key.pem";
  chmod(key.c_str(), 0644);
  expect_refused(ks2, key, "private key readable by others");
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecurityBadKeystore,
                         ::testing::Values(Vendor::fastdds, Vendor::cyclonedds),
                         [](const auto& info) { return vendor_text(info.param); });

// ---- who starts the handshake -----------------------------------------------------------------

// Every identity's participant, on each vendor, gets the GUID prefix the keystore tool derived
// from its certificate, and every Cyclone DDS prefix is below every Fast DDS prefix: across
// vendors the Cyclone side starts each handshake.
TEST(SecurityGuidOrder, CycloneSideHoldsTheLowerGuidForEveryPairAcrossVendors) {
  const std::string ks = make_keystore("guids");
  std::vector<std::string> cyclone, fast;
  for (Vendor v : {Vendor::cyclonedds, Vendor::fastdds}) {
    const int domain = kDomainGuids + (v == Vendor::fastdds ? 1 : 0);
    for (const char* id : kIdentities) {
      auto p = Participant::create(secure_config(v, domain, ks, id));
      const std::string prefix = p->guid_prefix();
      const std::string expected = security_guid_prefix(identity_folder(ks, id, v) + "/cert.pem");
      EXPECT_EQ(prefix.substr(0, 12), expected) << id << " on " << vendor_text(v);
      (v == Vendor::cyclonedds ? cyclone : fast).push_back(prefix);
    }
  }
  for (const std::string& c : cyclone) {
    for (const std::string& f : fast) EXPECT_LT(c, f);
  }
}

// ---- an intruder without identity -------------------------------------------------------------

struct Pairing {
  Vendor plant, intruder;
};
// The intruder's vendor is also the operator's. A Cyclone DDS plant with a Fast DDS operator is
// the pairing that needs the encrypted topics protected per submessage: with payload protection
// only, the Fast DDS operator's fault command writer never paired with the Cyclone DDS plant's
// reader (docs/security.md, "Across vendors").
const Pairing kPairings[] = {{Vendor::fastdds, Vendor::fastdds},
                             {Vendor::cyclonedds, Vendor::cyclonedds},
                             {Vendor::fastdds, Vendor::cyclonedds},
                             {Vendor::cyclonedds, Vendor::fastdds}};

class SecurityIntruder : public ::testing::TestWithParam<int> {};

// A participant without identity on the secure plant's domain matches nothing, reads nothing,
// and its fault command never reaches the plant; the same command from the operator does.
TEST_P(SecurityIntruder, WithoutIdentityMatchesNothingAndItsFaultNeverReachesThePlant) {
  const Pairing pairing = kPairings[GetParam()];
  const int domain = kDomainIntruder + GetParam();
  const std::string ks = make_keystore("intruder-" + std::to_string(GetParam()));
  const std::string log = ks + "/../plant.log";
  test::Child plant({test::bin("amsys-plant"), "--dds", vendor_text(pairing.plant), "--domain",
                     std::to_string(domain), "--security", ks},
                    log);
  ASSERT_TRUE(test::wait_for_line(log, "DDS Security on", 20)) << read_file(log);

  ParticipantConfig plain;
  plain.vendor = pairing.intruder;
  plain.domain = domain;
  plain.name = "intruder";
  auto intruder = Participant::create(plain);
  std::atomic<int> states{0}, measurements{0};
  auto state_reader = intruder->reader<msg::PlantFaultState>(
      TopicId::plant_fault_state, {.on_data = [&](const msg::PlantFaultState&) { ++states; }});
  auto meas_reader = intruder->reader<msg::Measurement>(
      TopicId::measurement, {.on_data = [&](const msg::Measurement&) { ++measurements; }});
  auto writer = intruder->writer<msg::FaultCommand>(TopicId::fault_command);
  msg::FaultCommand fault{};
  fault.command_id = 4242;
  fault.action = static_cast<std::uint8_t>(msg::FaultAction::inject);
  fault.actuator = 1;  // rotor2
  fault.loss = 0.5;
  fault.drag_ratio_gain = 1.0;
  fault.at_ns = -1;
  const auto end = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < end) {
    writer->write(fault);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(writer->matched_count(), 0);
  EXPECT_EQ(state_reader->matched_count(), 0);
  EXPECT_EQ(meas_reader->matched_count(), 0);
  EXPECT_EQ(states.load(), 0);
  EXPECT_EQ(measurements.load(), 0) << "the plant publishes at 1 kHz; none may reach the intruder";

  const nlohmann::json before = plant_state(pairing.plant, domain, ks);
  ASSERT_TRUE(before.is_object());
  EXPECT_NE(before["last_command_id"], 4242) << before.dump();
  EXPECT_EQ(before["thrust_efficiency"][1], 1.0) << before.dump();

  // The operator's identity may: the same fault, confirmed by the plant.
  const auto inject = test::run(test::bin("amsys-fault") + " inject --actuator rotor2 --loss 0.5" +
                                " --timeout 10 --dds " + vendor_text(pairing.intruder) +
                                " --domain " + std::to_string(domain) + " --security " + ks);
  EXPECT_EQ(inject.exit_code, 0) << inject.out;
  const nlohmann::json after = plant_state(pairing.plant, domain, ks);
  EXPECT_EQ(after["thrust_efficiency"][1], 0.5) << after.dump();
  plant.signal(SIGTERM);
  EXPECT_EQ(plant.wait(), 0);
}

INSTANTIATE_TEST_SUITE_P(Pairings, SecurityIntruder, ::testing::Range(0, 4), [](const auto& info) {
  const Pairing p = kPairings[info.param];
  return "plant_" + vendor_text(p.plant) + "_intruder_" + vendor_text(p.intruder);
});

// ---- valid identities without the permission ---------------------------------------------------

class SecurityPermissions : public ::testing::TestWithParam<Vendor> {};

// The estimator's identity is valid but may write neither actuator nor fault commands: both
// writers are refused at creation, and the plant's state shows nothing of it.
TEST_P(SecurityPermissions, WriterWithoutPermissionIsRefusedAtCreation) {
  const Vendor v = GetParam();
  const int domain = kDomainNoPermission + (v == Vendor::fastdds ? 0 : 1);
  const std::string ks = make_keystore("nopermission-" + vendor_text(v));
  const std::string log = ks + "/../plant.log";
  test::Child plant({test::bin("amsys-plant"), "--dds", vendor_text(v), "--domain",
                     std::to_string(domain), "--security", ks},
                    log);
  ASSERT_TRUE(test::wait_for_line(log, "DDS Security on", 20)) << read_file(log);
  {
    auto estimator = Participant::create(secure_config(v, domain, ks, "estimator"));
    EXPECT_THROW(estimator->writer<msg::ActuatorCommand>(TopicId::actuator_command),
                 TransportError);
    EXPECT_THROW(estimator->writer<msg::FaultCommand>(TopicId::fault_command), TransportError);
    // What it may do, it can: it reads the measurements the plant publishes.
    std::atomic<int> measurements{0};
    auto reader = estimator->reader<msg::Measurement>(
        TopicId::measurement, {.on_data = [&](const msg::Measurement&) { ++measurements; }});
    EXPECT_TRUE(detail::wait_until([&] { return measurements.load() > 10; }, 15s))
        << "an estimator identity reads no measurement";
  }
  const nlohmann::json state = plant_state(v, domain, ks);
  EXPECT_EQ(state["thrust_efficiency"][1], 1.0) << state.dump();
  EXPECT_EQ(state["refused_commands"], 0) << state.dump();
  plant.signal(SIGTERM);
  EXPECT_EQ(plant.wait(), 0);
}

// The read-only identity echoes what the plant publishes but cannot publish a fault command.
TEST_P(SecurityPermissions, ReadOnlyIdentityEchoesButCannotPublish) {
  const Vendor v = GetParam();
  const int domain = kDomainReadOnly + (v == Vendor::fastdds ? 0 : 1);
  const std::string ks = make_keystore("readonly-" + vendor_text(v));
  const std::string log = ks + "/../plant.log";
  test::Child plant({test::bin("amsys-plant"), "--dds", vendor_text(v), "--domain",
                     std::to_string(domain), "--security", ks},
                    log);
  ASSERT_TRUE(test::wait_for_line(log, "DDS Security on", 20)) << read_file(log);
  const std::string common =
      " --dds " + vendor_text(v) + " --domain " + std::to_string(domain) + " --security " + ks;
  const auto echo = test::run(test::bin("amsys-topic") + " echo plant_fault_state --count 1" +
                              " --timeout 15 --json" + common);
  EXPECT_EQ(echo.exit_code, 0) << echo.out;
  EXPECT_NE(echo.out.find("thrust_efficiency"), std::string::npos) << echo.out;
  const auto pub = test::run(test::bin("amsys-topic") +
                             " pub fault_command '{\"command_id\": 77, \"action\": 1, "
                             "\"actuator\": 1, \"loss\": 0.5}' --count 1 --wait 1" +
                             common + " --security-identity observer");
  EXPECT_EQ(pub.exit_code, 1) << pub.out;
  // fastdds: create_datawriter(amsys/fault_command) failed; cyclonedds: dds_create_writer(...)
  EXPECT_NE(pub.out.find("amsys/fault_command) failed"), std::string::npos) << pub.out;
  const nlohmann::json state = plant_state(v, domain, ks);
  EXPECT_NE(state["last_command_id"], 77) << state.dump();
  EXPECT_EQ(state["thrust_efficiency"][1], 1.0) << state.dump();
  plant.signal(SIGTERM);
  EXPECT_EQ(plant.wait(), 0);
}

INSTANTIATE_TEST_SUITE_P(Vendors, SecurityPermissions,
                         ::testing::Values(Vendor::fastdds, Vendor::cyclonedds),
                         [](const auto& info) { return vendor_text(info.param); });

}  // namespace
