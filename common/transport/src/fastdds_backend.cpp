// Fast DDS (C++ API) backend. The only file that includes Fast DDS headers, with the generated
// amsysPubSubTypes.h; the message mapping for this vendor is the AMSYS_MESSAGES expansion below.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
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

#include <atomic>
#include <map>
#include <mutex>

#include "amsys/transport/transport.hpp"
#include "copy_fields.hpp"
#include "fastdds/amsysPubSubTypes.h"
#include "net.hpp"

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
#define AMSYS_F_MAPPING(Type, FIELDS)                                    \
  [[maybe_unused]] void copy(::amsys::dds::Type& d, const msg::Type& s); \
  [[maybe_unused]] void copy(msg::Type& d, const ::amsys::dds::Type& s); \
  void copy(::amsys::dds::Type& d, const msg::Type& s) {                 \
    FIELDS(AMSYS_TO_F)                                                   \
  }                                                                      \
  void copy(msg::Type& d, const ::amsys::dds::Type& s) {                 \
    FIELDS(AMSYS_FROM_F)                                                 \
  }
AMSYS_MESSAGES(AMSYS_F_MAPPING)
#undef AMSYS_F_MAPPING
#undef AMSYS_FROM_F
#undef AMSYS_TO_F

struct FastType {
  fdds::TopicDataType* (*make_type)();
  void (*to_vendor)(const void* project, void* vendor);
  void (*from_vendor)(const void* vendor, void* project);
  void (*construct_project)(void* storage);
  std::size_t project_size;
};

#define AMSYS_F_TYPE(Type, FIELDS)                                                          \
  FastType{[]() -> fdds::TopicDataType* { return new ::amsys::dds::Type##PubSubType(); },   \
           [](const void* p, void* v) {                                                     \
             copy(*static_cast<::amsys::dds::Type*>(v), *static_cast<const msg::Type*>(p)); \
           },                                                                               \
           [](const void* v, void* p) {                                                     \
             copy(*static_cast<msg::Type*>(p), *static_cast<const ::amsys::dds::Type*>(v)); \
           },                                                                               \
           [](void* p) { new (p) msg::Type{}; }, sizeof(msg::Type)},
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
void apply_qos(EntityQos& q, const Qos& qos) {
  q.reliability().kind = qos.reliability == Reliability::reliable
                             ? fdds::RELIABLE_RELIABILITY_QOS
                             : fdds::BEST_EFFORT_RELIABILITY_QOS;
  if (qos.history_depth > 0) {
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = qos.history_depth;
  } else {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  }
  q.durability().kind = qos.durability == Durability::transient_local
                            ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                            : fdds::VOLATILE_DURABILITY_QOS;
  if (qos.deadline.count() > 0) q.deadline().period = duration_of(qos.deadline);
  if (qos.liveliness_lease.count() > 0) {
    q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = duration_of(qos.liveliness_lease);
  }
  // Data-sharing dropped samples with keep-last 1 on this Fast DDS: off everywhere
  // (docs/architecture.md, "QoS table").
  q.data_sharing().off();
  if constexpr (requires { q.representation(); }) {
    q.representation().m_value.clear();
    q.representation().m_value.push_back(fdds::XCDR_DATA_REPRESENTATION);
  }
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

std::string rc_text(const ReturnCode& rc) {
  return std::to_string(rc());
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
    qos.transport().user_transports.push_back(udp);
    auto& builtin = qos.wire_protocol().builtin;
    if (config.interface.empty()) {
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

    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        config.domain, qos, this, fdds::StatusMask::none());
    if (participant_ == nullptr) {
      throw TransportError("fastdds: create_participant(domain " + std::to_string(config.domain) +
                           ") failed");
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

// ---- writer -----------------------------------------------------------------------------------
class FastWriter final : public WriterImpl, public fdds::DataWriterListener {
 public:
  FastWriter(std::shared_ptr<FastParticipant> participant, const TopicSpec& spec, const Qos& qos,
             WriterEvents events)
      : participant_(std::move(participant)),
        type_(type_of(spec.kind)),
        events_(std::move(events)) {
    fdds::Topic* topic = participant_->topic(spec);
    type_support_ = participant_->type_support(spec);
    vendor_sample_ = type_support_.create_data();
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    apply_qos(q, qos);
    if (qos.liveliness_lease.count() > 0) {
      q.liveliness().announcement_period = duration_of(qos.liveliness_lease / 5);
    }
    q.reliable_writer_qos().times.heartbeatPeriod = qos.heartbeat_period.count() > 0
                                                        ? duration_of(qos.heartbeat_period)
                                                        : Duration_t(0, 50000000);
    writer_ = participant_->publisher()->create_datawriter(topic, q, this, fdds::StatusMask::all());
    if (writer_ == nullptr) {
      type_support_.delete_data(vendor_sample_);
      throw TransportError("fastdds: create_datawriter(" + std::string(spec.name) + ") failed");
    }
  }
  ~FastWriter() override {
    writer_->set_listener(nullptr);
    participant_->publisher()->delete_datawriter(writer_);
    type_support_.delete_data(vendor_sample_);
  }

  void write(const void* sample) override {
    std::lock_guard lock(mutex_);
    type_.to_vendor(sample, vendor_sample_);
    if (!writer_->write(vendor_sample_)) throw TransportError("fastdds: write failed");
  }
  int matched() const override { return matched_.load(); }
  bool wait_for_acks(std::chrono::nanoseconds timeout) override {
    return writer_->wait_for_acknowledgments(duration_of(timeout)) == ReturnCode::RETCODE_OK;
  }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (events_.on_matched) events_.on_matched(s.current_count);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& s) override {
    if (events_.on_deadline_missed)
      events_.on_deadline_missed(static_cast<std::uint64_t>(s.total_count));
  }

 private:
  std::shared_ptr<FastParticipant> participant_;
  const FastType& type_;
  WriterEvents events_;
  fdds::TypeSupport type_support_;
  void* vendor_sample_ = nullptr;  // one sample, allocated at creation
  fdds::DataWriter* writer_ = nullptr;
  std::mutex mutex_;
  std::atomic<int> matched_{0};
};

// ---- reader -----------------------------------------------------------------------------------
// Fast DDS 2.9 re-arms a reader's deadline timer with the time left truncated to whole
// milliseconds, so a 3 ms deadline fires 2.0-2.9 ms after the last sample: a third of the
// events at 1 kHz would be false. Requesting ceil(D) + 1 ms makes it fire no earlier than D after
// the last sample (and before D + 1 ms), as Cyclone DDS does. A requested deadline longer than
// the offered one stays compatible with every writer.
Qos reader_qos(Qos qos) {
  if (qos.deadline.count() > 0) {
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(qos.deadline);
    qos.deadline = ms + std::chrono::milliseconds(1);
  }
  return qos;
}

class FastReader final : public ReaderImpl, public fdds::DataReaderListener {
 public:
  FastReader(std::shared_ptr<FastParticipant> participant, const TopicSpec& spec, const Qos& qos,
             SampleCallback on_data, ReaderEvents events)
      : participant_(std::move(participant)),
        type_(type_of(spec.kind)),
        on_data_(std::move(on_data)),
        events_(std::move(events)),
        project_sample_(type_.project_size) {
    type_.construct_project(project_sample_.data());
    fdds::Topic* topic = participant_->topic(spec);
    type_support_ = participant_->type_support(spec);
    vendor_sample_ = type_support_.create_data();
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    apply_qos(q, reader_qos(qos));
    reader_ =
        participant_->subscriber()->create_datareader(topic, q, this, fdds::StatusMask::all());
    if (reader_ == nullptr) {
      type_support_.delete_data(vendor_sample_);
      throw TransportError("fastdds: create_datareader(" + std::string(spec.name) + ") failed");
    }
  }
  ~FastReader() override {
    reader_->set_listener(nullptr);
    participant_->subscriber()->delete_datareader(reader_);
    type_support_.delete_data(vendor_sample_);
  }

  int matched() const override { return matched_.load(); }
  int alive_writers() const override { return alive_.load(); }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(vendor_sample_, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data || !on_data_) continue;
      type_.from_vendor(vendor_sample_, project_sample_.data());
      on_data_(project_sample_.data(), SampleInfo{info.source_timestamp.to_ns()});
    }
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    matched_.store(s.current_count);
    if (events_.on_matched) events_.on_matched(s.current_count);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    if (events_.on_deadline_missed)
      events_.on_deadline_missed(static_cast<std::uint64_t>(s.total_count));
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    alive_.store(s.alive_count);
    if (events_.on_liveliness_changed)
      events_.on_liveliness_changed(s.alive_count, s.not_alive_count);
  }

 private:
  std::shared_ptr<FastParticipant> participant_;
  const FastType& type_;
  SampleCallback on_data_;
  ReaderEvents events_;
  fdds::TypeSupport type_support_;
  void* vendor_sample_ = nullptr;
  std::vector<std::byte> project_sample_;
  fdds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
  std::atomic<int> alive_{0};
};

class FastBackend final : public Backend {
 public:
  explicit FastBackend(const ParticipantConfig& config)
      : participant_(std::make_shared<FastParticipant>(config)) {}

  std::unique_ptr<WriterImpl> create_writer(const TopicSpec& topic, const Qos& qos,
                                            WriterEvents events) override {
    return std::make_unique<FastWriter>(participant_, topic, qos, std::move(events));
  }
  std::unique_ptr<ReaderImpl> create_reader(const TopicSpec& topic, const Qos& qos,
                                            SampleCallback on_data, ReaderEvents events) override {
    return std::make_unique<FastReader>(participant_, topic, qos, std::move(on_data),
                                        std::move(events));
  }
  std::vector<DiscoveredEndpoint> discovered() override { return participant_->discovered(); }

 private:
  std::shared_ptr<FastParticipant> participant_;
};

}  // namespace

std::string fastdds_type_name(msg::MessageKind kind) {
  return fdds::TypeSupport(type_of(kind).make_type()).get_type_name();
}

std::unique_ptr<Backend> make_fastdds_backend(const ParticipantConfig& config) {
  return std::make_unique<FastBackend>(config);
}

}  // namespace amsys::transport::detail
