// Fast DDS (C++ API) backend. The only file that includes Fast DDS headers, with the generated
// amsysPubSubTypes.h; the message mapping for this vendor is the AMSYS_MESSAGES expansion below.
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/FileConsumer.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>

#include "amsys/transport/security.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/system.hpp"
#include "backend_common.hpp"
#include "copy_fields.hpp"
#include "fastdds/amsysPubSubTypes.h"
#include "net.hpp"
#include "receive_check.hpp"

namespace amsys::transport::detail {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::Duration_t;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

using ::amsys::transport::detail::copy;  // the field-level overloads

// ---- message mapping --------------------------------------------------------------------------
#define AMSYS_TO_F(type, name, unit) copy(d.name(), s.name);
#define AMSYS_FROM_F(type, name, unit) copy(d.name, s.name());
#define AMSYS_F_MAPPING(Type, FIELDS) \
  AMSYS_VENDOR_COPY(::amsys::dds::Type, Type, FIELDS, AMSYS_TO_F, AMSYS_FROM_F)
AMSYS_MESSAGES(AMSYS_F_MAPPING)
#undef AMSYS_F_MAPPING
#undef AMSYS_FROM_F
#undef AMSYS_TO_F

struct FastType {
  MessageOps ops;
  fdds::TopicDataType* (*make_type)();
};

// Logs a sample dropped because it did not deserialize.
void note_undecodable(const char* type, const char* what) {
  static ThrottledCount undecodable;
  if (const auto [n, log] = undecodable.add(util::monotonic_ns()); log) {
    spdlog::warn("fastdds: dropped a {} sample that does not deserialize ({}); {} so far", type,
                 what, n);
  }
}

// The generated type with its deserialization guarded: the generated code lets Fast CDR's
// exceptions other than "not enough memory" through (a bad encapsulation header throws
// BadParamException), which would end the process from the reader's thread. A sample that does
// not deserialize is dropped and counted instead.
template <class Generated>
class GuardedType final : public Generated {
 public:
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (const std::exception& e) {
      note_undecodable(this->getName(), e.what());
      return false;
    }
  }
};

#define AMSYS_F_TYPE(Type, FIELDS)                              \
  FastType{                                                     \
      message_ops<::amsys::dds::Type, msg::Type, copy, copy>(), \
      []() -> fdds::TopicDataType* { return new GuardedType<::amsys::dds::Type##PubSubType>(); }},
const FastType kTypes[] = {AMSYS_MESSAGES(AMSYS_F_TYPE)};
#undef AMSYS_F_TYPE

const FastType& type_of(msg::MessageKind kind) {
  return kTypes[static_cast<int>(kind)];
}

Duration_t duration_of(std::chrono::nanoseconds ns) {
  return Duration_t(static_cast<int32_t>(ns.count() / 1000000000),
                    static_cast<uint32_t>(ns.count() % 1000000000));
}

template <class EntityQos>
void map_qos(EntityQos& q, const QosPolicy& qos) {
  q.reliability().kind = qos.reliability == Reliability::reliable
                             ? fdds::RELIABLE_RELIABILITY_QOS
                             : fdds::BEST_EFFORT_RELIABILITY_QOS;
  if (qos.history == History::keep_last) {
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = qos.depth;
  } else {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  }
  q.durability().kind = qos.durability == Durability::transient_local
                            ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                            : fdds::VOLATILE_DURABILITY_QOS;
  if (qos.deadline) q.deadline().period = duration_of(*qos.deadline);
  if (qos.liveliness_lease) {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration_of(*qos.liveliness_lease);
  }
  // Data-sharing dropped samples with keep-last 1 on this Fast DDS: off everywhere
  // (docs/architecture.md, "QoS table").
  q.data_sharing().off();
  if constexpr (requires { q.representation(); }) {
    q.representation().m_value.clear();
    q.representation().m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
  }
}

// A writer also announces its liveliness five times a lease, and sends a heartbeat every 50 ms
// unless the topic asks for another period.
fdds::DataWriterQos writer_qos(const QosPolicy& qos) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  map_qos(q, qos);
  if (qos.liveliness_lease) {
    q.liveliness().announcement_period = duration_of(*qos.liveliness_lease / 5);
  }
  q.reliable_writer_qos().times.heartbeatPeriod =
      duration_of(qos.heartbeat_period.value_or(std::chrono::milliseconds(50)));
  return q;
}

// Fast DDS 2.9 re-arms a reader's deadline timer with the time left truncated to whole
// milliseconds, so a 3 ms deadline fires 2.0-2.9 ms after the last sample: a third of the
// events at 1 kHz would be false. Requesting ceil(D) + 1 ms makes it fire no earlier than D after
// the last sample (and before D + 1 ms), as Cyclone DDS does. A requested deadline longer than
// the offered one stays compatible with every writer.
fdds::DataReaderQos reader_qos(QosPolicy qos) {
  if (qos.deadline) {
    qos.deadline =
        std::chrono::ceil<std::chrono::milliseconds>(*qos.deadline) + std::chrono::milliseconds(1);
  }
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  map_qos(q, qos);
  return q;
}

// Port 0: Fast DDS derives the well-known ports from domain and participant (for an initial peer:
// every participant's metatraffic unicast port).
rtps::Locator_t udp_locator(const std::string& ipv4, std::uint32_t port = 0) {
  rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, ipv4);
  locator.port = port;
  return locator;
}

// The builtin plugins of DDS Security, from the keystore's files; Fast DDS reads only absolute
// file:// URIs (docs/security.md).
void set_security(fdds::DomainParticipantQos& qos, const SecurityFiles& f) {
  auto& p = qos.properties().properties();
  const auto uri = [](const std::string& path) { return "file://" + path; };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back(auth + "identity_ca", uri(f.identity_ca));
  p.emplace_back(auth + "identity_certificate", uri(f.identity_certificate));
  p.emplace_back(auth + "private_key", uri(f.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back(access + "permissions_ca", uri(f.permissions_ca));
  p.emplace_back(access + "governance", uri(f.governance));
  p.emplace_back(access + "permissions", uri(f.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

// The vendor's own log, for diagnosing discovery and the security handshakes
// (docs/security.md, "Vendor logs"): AMSYS_DDS_TRACE=DIR writes Fast DDS's warnings and errors
// (this build compiles its info messages out) to DIR/fastdds-PID.log. Once per process.
void start_vendor_log() {
  static std::once_flag once;
  std::call_once(once, [] {
    const std::string dir = util::env_or("AMSYS_DDS_TRACE", "");
    if (dir.empty()) return;
    const std::string file = dir + "/fastdds-" + std::to_string(::getpid()) + ".log";
    fdds::Log::RegisterConsumer(std::make_unique<fdds::FileConsumer>(file));
    fdds::Log::SetVerbosity(fdds::Log::Kind::Warning);
  });
}

std::string hex_of(const unsigned char* bytes, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    out += digits[bytes[i] >> 4];
    out += digits[bytes[i] & 15];
  }
  return out;
}

std::string rc_text(const ReturnCode& rc) {
  return std::to_string(rc());
}

// ---- guarded UDP ------------------------------------------------------------------------------
// Fast DDS's UDP transport behind a check of every received datagram: one that would abort the
// receiver or tie up its thread (rtps_drop_reason, docs/reliability.md) is dropped, counted and
// logged (the first one, then at most once every 5 s), and the participant goes on. Sending is
// unchanged.
namespace ftr = eprosima::fastdds::rtps;

struct GuardedUdpDescriptor final : public ftr::ChainingTransportDescriptor {
  explicit GuardedUdpDescriptor(std::shared_ptr<ftr::UDPv4TransportDescriptor> udp)
      : ftr::ChainingTransportDescriptor(std::move(udp)) {}
  ftr::TransportInterface* create_transport() const override;
};

class GuardedUdpTransport final : public ftr::ChainingTransport {
 public:
  explicit GuardedUdpTransport(const GuardedUdpDescriptor& d)
      : ftr::ChainingTransport(d), descriptor_(d) {}

  ftr::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(rtps::SenderResource* low, const rtps::octet* buffer, std::uint32_t size,
            ftr::LocatorsIterator* begin, ftr::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(ftr::TransportReceiverInterface* next, const rtps::octet* buffer, std::uint32_t size,
               const rtps::Locator_t& local, const rtps::Locator_t& remote) override {
    if (check_.passes(buffer, size, [&] {
          return rtps::IPLocator::ip_to_string(remote) + ":" + std::to_string(remote.port);
        })) {
      next->OnDataReceived(buffer, size, local, remote);
    }
  }

 private:
  GuardedUdpDescriptor descriptor_;
  ReceiveCheck check_{"fastdds"};
};

ftr::TransportInterface* GuardedUdpDescriptor::create_transport() const {
  return new GuardedUdpTransport(*this);
}

// ---- participant ------------------------------------------------------------------------------
class FastParticipant final : public fdds::DomainParticipantListener {
 public:
  explicit FastParticipant(const ParticipantConfig& config) {
    const InterfaceAddress itf = resolve_interface(config.interface);
    fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
    qos.name(config.name);
    // UDP on one interface only (docs/architecture.md, "Network reach"): the whitelist keeps every
    // socket on it; unicast initial peers replace multicast discovery on loopback.
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back(itf.ipv4);
    udp->maxInitialPeersRange = 40;
    qos.transport().user_transports.push_back(std::make_shared<GuardedUdpDescriptor>(udp));
    auto& builtin = qos.wire_protocol().builtin;
    if (!config.peers.empty()) {
      // Static peers: unicast discovery to each peer's participant ports (port 0: all of the
      // first maxInitialPeersRange), no multicast locator at all (docs/architecture.md,
      // "Discovery without multicast").
      for (const std::string& peer : config.peers) {
        builtin.initialPeersList.push_back(udp_locator(resolve_peer(peer)));
      }
    } else if (config.interface.empty()) {
      builtin.initialPeersList.push_back(udp_locator("127.0.0.1"));
    } else {
      // On a named interface, discovery also uses the standard SPDP multicast group, on its
      // well-known port (7400 + 250 * domain). With port 0 Fast DDS sends an initial peer's
      // announcements to the unicast ports of the group address, where no participant listens:
      // two Fast DDS participants then never found each other (Cyclone DDS announces on the
      // right port, so either vendor found Cyclone DDS).
      const rtps::Locator_t multicast = udp_locator(
          "239.255.0.1",
          qos.wire_protocol().port.getMulticastPort(static_cast<std::uint32_t>(config.domain)));
      builtin.initialPeersList.push_back(multicast);
      builtin.metatrafficMulticastLocatorList.push_back(multicast);
    }
    builtin.metatrafficUnicastLocatorList.push_back(udp_locator(itf.ipv4));
    qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator(itf.ipv4));
    // Short leases: a killed service is noticed well under a second
    // (docs/architecture.md, "QoS table").
    builtin.discovery_config.leaseDuration = Duration_t(1, 0);
    builtin.discovery_config.leaseDuration_announcementperiod = Duration_t(0, 200000000);
    if (const auto security = participant_security(config)) set_security(qos, *security);

    start_vendor_log();
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        config.domain, qos, this, fdds::StatusMask::none());
    if (participant_ == nullptr) {
      throw TransportError("fastdds: create_participant(domain " + std::to_string(config.domain) +
                           ") failed" +
                           (config.security.keystore.empty() ? "" : " (DDS Security refused it)"));
    }
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw TransportError("fastdds: create_publisher/create_subscriber failed");
    }
  }

  ~FastParticipant() override {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  fdds::Topic* topic(const TopicSpec& spec) {
    std::lock_guard lock(mutex_);
    const std::string name(spec.name);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(type_of(spec.kind).make_type());
    const std::string type_name = type.get_type_name();
    if (participant_->find_type(type_name).empty()) {
      const ReturnCode rc = type.register_type(participant_);
      if (rc != ReturnCode::RETCODE_OK) {
        throw TransportError("fastdds: register_type(" + type_name + ") failed: " + rc_text(rc));
      }
    }
    fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw TransportError("fastdds: create_topic(" + name + ") failed");
    topics_[name] = topic;
    return topic;
  }

  fdds::TypeSupport type_support(const TopicSpec& spec) {
    return participant_->find_type(
        std::string(fdds::TypeSupport(type_of(spec.kind).make_type()).get_type_name()));
  }

  std::string guid_prefix() const {
    const auto& prefix = participant_->guid().guidPrefix;
    return hex_of(prefix.value, rtps::GuidPrefix_t::size);
  }

  fdds::Publisher* publisher() const { return publisher_; }
  fdds::Subscriber* subscriber() const { return subscriber_; }

  std::vector<DiscoveredEndpoint> discovered() {
    std::lock_guard lock(mutex_);
    std::vector<DiscoveredEndpoint> out;
    for (const auto& [guid, endpoint] : endpoints_) out.push_back(endpoint);
    return out;
  }

  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    record(info.info.guid(), info.info.topicName().to_string(), info.info.typeName().to_string(),
           true,
           info.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER ||
               info.status == rtps::WriterDiscoveryInfo::CHANGED_QOS_WRITER);
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               rtps::ReaderDiscoveryInfo&& info) override {
    record(info.info.guid(), info.info.topicName().to_string(), info.info.typeName().to_string(),
           false,
           info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER ||
               info.status == rtps::ReaderDiscoveryInfo::CHANGED_QOS_READER);
  }

 private:
  void record(const rtps::GUID_t& guid, std::string topic, std::string type, bool writer,
              bool alive) {
    std::lock_guard lock(mutex_);
    std::ostringstream key;
    key << guid;
    if (alive) {
      endpoints_[key.str()] = {std::move(topic), std::move(type), writer};
    } else {
      endpoints_.erase(key.str());
    }
  }

  std::mutex mutex_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, DiscoveredEndpoint> endpoints_;
};

// What a writer and a reader both hold: the participant, the topic and one sample of its vendor
// type, allocated at creation (the writer converts into it, the reader takes into it).
class FastEndpoint {
 public:
  FastEndpoint(FastParticipant& participant, const TopicSpec& spec)
      : participant_(participant),
        topic_(participant.topic(spec)),  // registers the type the sample is of
        type_support_(participant.type_support(spec)),
        sample_(type_support_.create_data()) {}
  ~FastEndpoint() { type_support_.delete_data(sample_); }
  FastEndpoint(const FastEndpoint&) = delete;
  FastEndpoint& operator=(const FastEndpoint&) = delete;

  FastParticipant& participant() const { return participant_; }
  fdds::Topic* topic() const { return topic_; }
  void* sample() const { return sample_; }

 private:
  FastParticipant& participant_;
  fdds::Topic* topic_;
  fdds::TypeSupport type_support_;
  void* sample_;
};

// ---- writer -----------------------------------------------------------------------------------
class FastWriter final : public fdds::DataWriterListener {
 public:
  FastWriter(FastParticipant& participant, const TopicSpec& spec, const QosPolicy& qos,
             WriterListener& listener)
      : endpoint_(participant, spec), listener_(listener) {
    writer_ = endpoint_.participant().publisher()->create_datawriter(
        endpoint_.topic(), writer_qos(qos), this, fdds::StatusMask::all());
    if (writer_ == nullptr) {
      throw TransportError("fastdds: create_datawriter(" + std::string(spec.name) + ") failed");
    }
  }
  ~FastWriter() override {
    writer_->set_listener(nullptr);
    // Empty the history first, under the writer's own lock. Deleting a reliable writer whose
    // samples a reader had not acknowledged (one that had just gone away) hung now and then:
    // RTPSWriter::deinit() waited in release_change() while the periodic heartbeat, armed by the
    // unacknowledged samples, looped in StatefulWriter::add_gaps_for_holes_in_history_() over a
    // history that deinit() was releasing (seen with gdb; docs/reliability.md, "The recorder
    // test that hung"). With the history empty, deinit() has nothing to release.
    std::size_t removed = 0;
    writer_->clear_history(&removed);
    endpoint_.participant().publisher()->delete_datawriter(writer_);
  }

  void* sample() { return endpoint_.sample(); }
  void write() {
    if (!writer_->write(endpoint_.sample())) throw TransportError("fastdds: write failed");
  }
  bool wait_for_acks(std::chrono::nanoseconds timeout) {
    return writer_->wait_for_acknowledgments(duration_of(timeout)) == ReturnCode::RETCODE_OK;
  }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    listener_.matched(s.current_count);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& s) override {
    listener_.deadline_missed(static_cast<std::uint64_t>(s.total_count));
  }

 private:
  FastEndpoint endpoint_;
  WriterListener& listener_;
  fdds::DataWriter* writer_ = nullptr;
};

// ---- reader -----------------------------------------------------------------------------------
class FastReader final : public fdds::DataReaderListener {
 public:
  FastReader(FastParticipant& participant, const TopicSpec& spec, const QosPolicy& qos,
             ReaderListener& listener)
      : endpoint_(participant, spec), listener_(listener) {
    reader_ = endpoint_.participant().subscriber()->create_datareader(
        endpoint_.topic(), reader_qos(qos), this, fdds::StatusMask::all());
    if (reader_ == nullptr) {
      throw TransportError("fastdds: create_datareader(" + std::string(spec.name) + ") failed");
    }
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    endpoint_.participant().subscriber()->delete_datareader(reader_);
  }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(endpoint_.sample(), &info) == ReturnCode::RETCODE_OK) {
      if (info.valid_data) {
        listener_.sample(endpoint_.sample(), SampleInfo{info.source_timestamp.to_ns()});
      }
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    listener_.matched(s.current_count);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    listener_.deadline_missed(static_cast<std::uint64_t>(s.total_count));
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    listener_.liveliness_changed(s.alive_count, s.not_alive_count);
  }

 private:
  FastEndpoint endpoint_;
  ReaderListener& listener_;
  fdds::DataReader* reader_ = nullptr;
};

using FastDds = VendorOf<FastParticipant, FastWriter, FastReader, kTypes>;

}  // namespace

std::string fastdds_type_name(msg::MessageKind kind) {
  return fdds::TypeSupport(type_of(kind).make_type()).get_type_name();
}

std::unique_ptr<Backend> make_fastdds_backend(const ParticipantConfig& config) {
  return std::make_unique<BackendOf<FastDds>>(config);
}

}  // namespace amsys::transport::detail
