// Cyclone DDS (C API) backend. With cyclonedds_receive_check.c (Cyclone's ddsi headers, in C) the
// only file that includes Cyclone headers, with the generated amsys.h; the message mapping for
// this vendor is the AMSYS_MESSAGES expansion below.
#include <dds/dds.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <mutex>
#include <string>

#include "amsys/transport/security.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/system.hpp"
#include "backend_common.hpp"
#include "copy_fields.hpp"
#include "cyclonedds/amsys.h"
#include "cyclonedds_receive_check.h"
#include "net.hpp"
#include "receive_check.hpp"

// The check of every datagram the Cyclone DDS participants of this process read
// (cyclonedds_receive_check.c): one for the process, as its domains' sockets are.
extern "C" int amsys_cyclone_datagram_refused(const unsigned char* data, size_t size,
                                              const unsigned char* address, uint32_t port,
                                              int32_t kind) {
  // Never destroyed: Cyclone's receive threads run until the process's last moment (its domains
  // are deleted at exit, after static objects), and call this to the end.
  static auto* const check = new amsys::transport::detail::ReceiveCheck("cyclonedds");
  return check->passes(data, size,
                       [&] {
                         if (kind != 1) return std::string("a non-IPv4 sender");  // UDPv4
                         return std::to_string(address[12]) + "." + std::to_string(address[13]) +
                                "." + std::to_string(address[14]) + "." +
                                std::to_string(address[15]) + ":" + std::to_string(port);
                       })
             ? 0
             : 1;
}

namespace amsys::transport::detail {
namespace {

using ::amsys::transport::detail::copy;  // the field-level overloads

// ---- message mapping --------------------------------------------------------------------------
// The generated C structs have the project's field names, one way or the other.
#define AMSYS_C_FIELD(type, name, unit) copy(d.name, s.name);
#define AMSYS_C_MAPPING(Type, FIELDS) \
  AMSYS_VENDOR_COPY(amsys_dds_##Type, Type, FIELDS, AMSYS_C_FIELD, AMSYS_C_FIELD)
AMSYS_MESSAGES(AMSYS_C_MAPPING)
#undef AMSYS_C_MAPPING
#undef AMSYS_C_FIELD

struct CycloneType {
  MessageOps ops;
  const dds_topic_descriptor_t* descriptor;
  std::size_t vendor_size;
};

#define AMSYS_C_TYPE(Type, FIELDS)                                                              \
  CycloneType{message_ops<amsys_dds_##Type, msg::Type, copy, copy>(), &amsys_dds_##Type##_desc, \
              sizeof(amsys_dds_##Type)},
const CycloneType kTypes[] = {AMSYS_MESSAGES(AMSYS_C_TYPE)};
#undef AMSYS_C_TYPE

const CycloneType& type_of(msg::MessageKind kind) {
  return kTypes[static_cast<int>(kind)];
}

// ---- helpers ----------------------------------------------------------------------------------
void check(dds_return_t rc, const std::string& what) {
  if (rc < 0) {
    throw TransportError("cyclonedds: " + what + " failed: " + dds_strretcode(rc));
  }
}

dds_entity_t checked(dds_entity_t e, const std::string& what) {
  check(e, what);
  return e;
}

struct QosHandle {
  dds_qos_t* q = dds_create_qos();
  ~QosHandle() { dds_delete_qos(q); }
};

// The heartbeat period has no per-writer setting here (Qos::heartbeat_period says why).
void map_qos(dds_qos_t* q, const QosPolicy& qos) {
  dds_qset_reliability(q,
                       qos.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                                : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  const dds_history_kind_t history =
      qos.history == History::keep_last ? DDS_HISTORY_KEEP_LAST : DDS_HISTORY_KEEP_ALL;
  dds_qset_history(q, history, qos.depth);
  dds_qset_durability(q, qos.durability == Durability::transient_local
                             ? DDS_DURABILITY_TRANSIENT_LOCAL
                             : DDS_DURABILITY_VOLATILE);
  if (qos.durability == Durability::transient_local) {
    // Cyclone keeps for late joiners what the durability-service history says (default: the last
    // sample only), not the writer's history; Fast DDS keeps the writer's history. Make them agree.
    dds_qset_durability_service(q, 0, history, std::max(qos.depth, 1), DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  if (qos.deadline) dds_qset_deadline(q, qos.deadline->count());
  if (qos.liveliness_lease) {
    dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, qos.liveliness_lease->count());
  }
  // XCDR1 only: what fastddsgen's plain CDR speaks (docs/architecture.md, "Types on the wire").
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
}

std::string make_config(const ParticipantConfig& config) {
  const InterfaceAddress itf = resolve_interface(config.interface);
  const bool loopback = config.interface.empty();
  // Static peers: unicast discovery to them only (docs/architecture.md, "Discovery without
  // multicast").
  const bool unicast = loopback || !config.peers.empty();
  std::string xml = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  xml += "<NetworkInterface name=\"" + itf.name + "\"/>";
  xml += "</Interfaces>";
  // Loopback has no multicast here: discovery goes by unicast to the participant-index ports.
  xml +=
      unicast ? "<AllowMulticast>false</AllowMulticast>" : "<AllowMulticast>spdp</AllowMulticast>";
  xml += "</General><Discovery>";
  xml += "<ParticipantIndex>auto</ParticipantIndex>";
  xml += "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>";
  if (!config.peers.empty()) {
    xml += "<Peers>";
    for (const std::string& peer : config.peers) xml += "<Peer address=\"" + peer + "\"/>";
    xml += "</Peers>";
  } else if (loopback) {
    xml += "<Peers><Peer address=\"127.0.0.1\"/></Peers>";
  }
  // Short leases: a killed service is noticed well under a second
  // (docs/architecture.md, "QoS table").
  xml += "<LeaseDuration>1s</LeaseDuration><SPDPInterval>200ms</SPDPInterval>";
  xml += "</Discovery>";
  if (config.mode == LoopMode::lockstep) {
    // The heartbeat period of the lockstep topics (topics.hpp): Cyclone sets it per domain.
    const std::string hb = std::to_string(kLockstepHeartbeatPeriod.count()) + "ms";
    xml += "<Internal><HeartbeatInterval min=\"1ms\" minsched=\"1ms\" max=\"" + hb + "\">" + hb +
           "</HeartbeatInterval></Internal>";
  }
  // The vendor's own trace, for diagnosing discovery and the security handshakes
  // (docs/security.md, "Vendor logs"): AMSYS_DDS_TRACE=DIR writes DIR/cyclonedds-PID.log.
  if (const std::string dir = util::env_or("AMSYS_DDS_TRACE", ""); !dir.empty()) {
    xml += "<Tracing><Category>fatal,error,warning,info,config,discovery</Category><OutputFile>" +
           dir + "/cyclonedds-" + std::to_string(::getpid()) + ".log</OutputFile></Tracing>";
  }
  xml += "</Domain></CycloneDDS>";
  return xml;
}

// The builtin plugins of DDS Security as participant properties: the plugin libraries by path
// (Debian installs them outside the loader's path), the keystore's files as file: URIs.
void set_security(dds_qos_t* q, const SecurityFiles& f) {
  const std::string dir = AMSYS_CYCLONE_SECURITY_DIR;
  const auto plugin = [&](const std::string& kind, const std::string& lib,
                          const std::string& suffix) {
    dds_qset_prop(q, ("dds.sec." + kind + ".library.path").c_str(),
                  (dir + "/libdds_security_" + lib + ".so").c_str());
    dds_qset_prop(q, ("dds.sec." + kind + ".library.init").c_str(), ("init_" + suffix).c_str());
    dds_qset_prop(q, ("dds.sec." + kind + ".library.finalize").c_str(),
                  ("finalize_" + suffix).c_str());
  };
  const auto uri = [](const std::string& path) { return "file:" + path; };
  plugin("auth", "auth", "authentication");
  plugin("access", "ac", "access_control");
  plugin("crypto", "crypto", "crypto");
  dds_qset_prop(q, "dds.sec.auth.identity_ca", uri(f.identity_ca).c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", uri(f.identity_certificate).c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", uri(f.private_key).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions_ca", uri(f.permissions_ca).c_str());
  dds_qset_prop(q, "dds.sec.access.governance", uri(f.governance).c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", uri(f.permissions).c_str());
}

// ---- entities ---------------------------------------------------------------------------------
class CycloneParticipant {
 public:
  explicit CycloneParticipant(const ParticipantConfig& config) {
    const std::string xml = make_config(config);
    const dds_entity_t domain =
        dds_create_domain(static_cast<dds_domainid_t>(config.domain), xml.c_str());
    // A second participant of this process on the same domain reuses the first one's domain.
    if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
      check(domain, "dds_create_domain(" + std::to_string(config.domain) + ")");
    }
    QosHandle qos;
    dds_qset_entity_name(qos.q, config.name.c_str());
    const auto security = participant_security(config);
    if (security) set_security(qos.q, *security);
    participant_ =
        checked(dds_create_participant(static_cast<dds_domainid_t>(config.domain), qos.q, nullptr),
                config.security.keystore.empty() ? "dds_create_participant"
                                                 : "dds_create_participant (DDS Security)");
    // The receive check, as Fast DDS's (docs/reliability.md): not with DDS Security, whose
    // message authentication refuses forged datagrams itself.
    if (!security && amsys_cyclone_check_receive(participant_) <= 0) {
      spdlog::warn(
          "cyclonedds: the receive check could not be put in front of the domain's "
          "sockets; malformed datagrams reach Cyclone DDS unchecked");
    }
    std::lock_guard lock(process_mutex());
    ++live_count();
    if (security) secure_seen() = true;
  }
  // The domain stays until the process ends: other participants of this process may share it.
  // With DDS Security, a domain left to the end of the process crashed it on the way out (the
  // security plugins' threads still ran): once a secure participant existed, the last participant
  // of the process deletes every domain.
  ~CycloneParticipant() {
    dds_delete(participant_);
    std::lock_guard lock(process_mutex());
    if (--live_count() == 0 && secure_seen()) dds_delete(DDS_CYCLONEDDS_HANDLE);
  }
  CycloneParticipant(const CycloneParticipant&) = delete;
  CycloneParticipant& operator=(const CycloneParticipant&) = delete;

  dds_entity_t handle() const { return participant_; }

  std::string guid_prefix() const {
    dds_guid_t guid{};
    check(dds_get_guid(participant_, &guid), "dds_get_guid");
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (int i = 0; i < 12; ++i) {
      out += digits[guid.v[i] >> 4];
      out += digits[guid.v[i] & 15];
    }
    return out;
  }

  dds_entity_t topic(const TopicSpec& spec) {
    std::lock_guard lock(mutex_);
    const std::string name(spec.name);
    return checked(dds_create_topic(participant_, type_of(spec.kind).descriptor, name.c_str(),
                                    nullptr, nullptr),
                   "dds_create_topic(" + name + ")");
  }

  std::vector<DiscoveredEndpoint> discovered() {
    std::lock_guard lock(mutex_);
    if (publications_ == 0) {
      publications_ = checked(
          dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
          "builtin publication reader");
      subscriptions_ = checked(
          dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr),
          "builtin subscription reader");
      // Builtin readers fill asynchronously; give discovery data a moment to arrive.
      dds_sleepfor(DDS_MSECS(300));
    }
    std::vector<DiscoveredEndpoint> out;
    read_builtin(publications_, true, out);
    read_builtin(subscriptions_, false, out);
    return out;
  }

 private:
  static void read_builtin(dds_entity_t reader, bool writers,
                           std::vector<DiscoveredEndpoint>& out) {
    constexpr int kMax = 256;
    void* samples[kMax] = {};
    dds_sample_info_t infos[kMax];
    const dds_return_t n =
        dds_read_mask(reader, samples, infos, kMax, kMax, DDS_ALIVE_INSTANCE_STATE);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      out.push_back(
          {e->topic_name ? e->topic_name : "", e->type_name ? e->type_name : "", writers});
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }

  static std::mutex& process_mutex() {
    static std::mutex m;
    return m;
  }
  static int& live_count() {
    static int n = 0;
    return n;
  }
  static bool& secure_seen() {
    static bool seen = false;
    return seen;
  }

  std::mutex mutex_;
  dds_entity_t participant_ = 0;
  dds_entity_t publications_ = 0;
  dds_entity_t subscriptions_ = 0;
};

// A writer or reader (create: dds_create_writer or dds_create_reader, which take the same
// arguments) of the topic with its QoS and a listener: `set_callbacks` installs the callbacks,
// each called with `arg`.
template <class SetCallbacks>
dds_entity_t create_endpoint(dds_entity_t (*create)(dds_entity_t, dds_entity_t, const dds_qos_t*,
                                                    const dds_listener_t*),
                             const char* what, CycloneParticipant& participant,
                             const TopicSpec& spec, const QosPolicy& qos, void* arg,
                             SetCallbacks set_callbacks) {
  const dds_entity_t topic = participant.topic(spec);
  QosHandle q;
  map_qos(q.q, qos);
  dds_listener_t* callbacks = dds_create_listener(arg);
  set_callbacks(callbacks);
  const dds_entity_t entity = create(participant.handle(), topic, q.q, callbacks);
  dds_delete_listener(callbacks);
  return checked(entity, std::string(what) + "(" + std::string(spec.name) + ")");
}

class CycloneWriter {
 public:
  CycloneWriter(CycloneParticipant& participant, const TopicSpec& spec, const QosPolicy& qos,
                WriterListener& listener)
      : vendor_sample_(type_of(spec.kind).vendor_size) {
    writer_ = create_endpoint(&dds_create_writer, "dds_create_writer", participant, spec, qos,
                              &listener, [](dds_listener_t* callbacks) {
                                dds_lset_publication_matched(callbacks, &on_matched);
                                dds_lset_offered_deadline_missed(callbacks, &on_deadline);
                              });
  }
  ~CycloneWriter() { dds_delete(writer_); }
  CycloneWriter(const CycloneWriter&) = delete;
  CycloneWriter& operator=(const CycloneWriter&) = delete;

  void* sample() { return vendor_sample_.data(); }
  void write() { check(dds_write(writer_, vendor_sample_.data()), "dds_write"); }
  bool wait_for_acks(std::chrono::nanoseconds timeout) {
    return dds_wait_for_acks(writer_, timeout.count()) == DDS_RETCODE_OK;
  }

 private:
  static void on_matched(dds_entity_t, const dds_publication_matched_status_t status, void* arg) {
    static_cast<WriterListener*>(arg)->matched(static_cast<int>(status.current_count));
  }
  static void on_deadline(dds_entity_t, const dds_offered_deadline_missed_status_t status,
                          void* arg) {
    static_cast<WriterListener*>(arg)->deadline_missed(status.total_count);
  }

  std::vector<std::byte> vendor_sample_;  // one sample, allocated at creation
  dds_entity_t writer_ = 0;
};

class CycloneReader {
 public:
  CycloneReader(CycloneParticipant& participant, const TopicSpec& spec, const QosPolicy& qos,
                ReaderListener& listener)
      : listener_(listener), vendor_sample_(type_of(spec.kind).vendor_size) {
    reader_ = create_endpoint(&dds_create_reader, "dds_create_reader", participant, spec, qos, this,
                              [](dds_listener_t* callbacks) {
                                dds_lset_data_available(callbacks, &on_data_available);
                                dds_lset_subscription_matched(callbacks, &on_matched);
                                dds_lset_requested_deadline_missed(callbacks, &on_deadline);
                                dds_lset_liveliness_changed(callbacks, &on_liveliness);
                              });
  }
  // Listener callbacks may be running; deleting the reader waits for them to finish.
  ~CycloneReader() { dds_delete(reader_); }
  CycloneReader(const CycloneReader&) = delete;
  CycloneReader& operator=(const CycloneReader&) = delete;

 private:
  static void on_data_available(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    void* samples[1] = {self->vendor_sample_.data()};
    dds_sample_info_t info;
    while (dds_take(reader, samples, &info, 1, 1) > 0) {
      if (info.valid_data) {
        self->listener_.sample(self->vendor_sample_.data(), SampleInfo{info.source_timestamp});
      }
    }
  }
  static void on_matched(dds_entity_t, const dds_subscription_matched_status_t status, void* arg) {
    static_cast<CycloneReader*>(arg)->listener_.matched(static_cast<int>(status.current_count));
  }
  static void on_deadline(dds_entity_t, const dds_requested_deadline_missed_status_t status,
                          void* arg) {
    static_cast<CycloneReader*>(arg)->listener_.deadline_missed(status.total_count);
  }
  static void on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
    static_cast<CycloneReader*>(arg)->listener_.liveliness_changed(
        static_cast<int>(status.alive_count), static_cast<int>(status.not_alive_count));
  }

  ReaderListener& listener_;
  std::vector<std::byte> vendor_sample_;  // allocated once; dds_take fills it in place
  dds_entity_t reader_ = 0;
};

using CycloneDds = VendorOf<CycloneParticipant, CycloneWriter, CycloneReader, kTypes>;

}  // namespace

std::string cyclonedds_type_name(msg::MessageKind kind) {
  return type_of(kind).descriptor->m_typename;
}

std::unique_ptr<Backend> make_cyclonedds_backend(const ParticipantConfig& config) {
  return std::make_unique<BackendOf<CycloneDds>>(config);
}

}  // namespace amsys::transport::detail
