#pragma once
// Vendor-neutral typed publish/subscribe over DDS (docs/architecture.md, "Transport API").
//
//   auto participant = Participant::create(config);          // Fast DDS or Cyclone DDS
//   auto writer = participant->writer<msg::Measurement>(TopicId::measurement);
//   auto reader = participant->reader<msg::Measurement>(TopicId::measurement,
//                     {.on_data = [](const msg::Measurement& m) { ... }});
//   writer->write(sample);
//
// Callbacks run on a vendor thread, one at a time per reader. No vendor header is visible here.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "amsys/transport/messages.hpp"
#include "amsys/transport/topics.hpp"

namespace amsys::transport {

enum class Vendor : std::uint8_t { fastdds, cyclonedds };

// The vendor when neither --dds nor AMSYS_DDS names one.
inline constexpr Vendor kDefaultVendor = Vendor::fastdds;
inline constexpr int kMaxDomainId = 232;  // RTPS port formula keeps ports below 65536

// "fastdds" or "cyclonedds"; throws UsageError naming the value otherwise.
Vendor parse_vendor(std::string_view name);
std::string_view vendor_name(Vendor vendor);

// DDS Security (docs/security.md): the keystore amsys-security made and the identity in it. An
// empty keystore: no security, as without --security.
struct SecurityConfig {
  std::string keystore;
  std::string identity;  // KEYSTORE/identities/IDENTITY.VENDOR/ holds its certificate and key
};

struct ParticipantConfig {
  Vendor vendor = kDefaultVendor;
  int domain = 0;
  // Empty: loopback only (docs/architecture.md, "Network reach"). Otherwise an interface name or
  // IPv4 address; DDS then uses that interface only.
  std::string interface;
  // Static peers (IPv4 addresses or host names): empty, discovery as above (multicast on a named
  // interface); otherwise unicast discovery to these peers only, multicast off
  // (docs/architecture.md, "Discovery without multicast").
  std::vector<std::string> peers;
  std::string name = "amsys";
  LoopMode mode = LoopMode::realtime;
  std::chrono::nanoseconds control_period = std::chrono::milliseconds(1);
  SecurityConfig security;
};

// Resolves --dds (or AMSYS_DDS, or the default), checks the domain id and the interface; the
// static peers from `peers` ("a;b", as --dds-peers), else $AMSYS_STATIC_PEERS, else none;
// throws UsageError with a one-line reason.
ParticipantConfig make_participant_config(const std::string& dds_flag, int domain,
                                          const std::string& interface, const std::string& name,
                                          const std::string& peers = "");

// Splits "a;b" (also "a,b"; blanks ignored) into addresses; throws UsageError on an empty item
// that is not a blank.
std::vector<std::string> parse_peers(const std::string& text);

// --security KEYSTORE and --security-identity NAME: NAME, or `default_identity` when empty.
// Without a keystore, no security (the identity is then ignored).
SecurityConfig security_config(const std::string& keystore, const std::string& identity,
                               const std::string& default_identity);

// Raised when a DDS entity cannot be created; the message names the vendor call that failed.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReaderEvents {
  std::function<void(std::uint64_t total_count)> on_deadline_missed;
  std::function<void(int alive_writers, int not_alive_writers)> on_liveliness_changed;
  std::function<void(int matched_writers)> on_matched;
};

struct WriterEvents {
  std::function<void(std::uint64_t total_count)> on_deadline_missed;
  std::function<void(int matched_readers)> on_matched;
};

// What the middleware tells of a sample besides its data.
struct SampleInfo {
  // The writer's clock (CLOCK_REALTIME, ns since the epoch) when it wrote the sample. The gap
  // between two samples of one writer is the writer's own, whatever delays the reader had.
  std::int64_t source_ns = 0;
};

template <class T>
struct ReaderCallbacks {
  std::function<void(const T&)> on_data{};
  ReaderEvents events{};
  // Used instead of on_data when set: the sample and its SampleInfo.
  std::function<void(const T&, const SampleInfo&)> on_data_info{};
};

// An endpoint seen on the domain by discovery (for amsys-topic list).
struct DiscoveredEndpoint {
  std::string topic;
  std::string type;
  bool is_writer = false;
};

namespace detail {

class WriterImpl {
 public:
  virtual ~WriterImpl() = default;
  virtual void write(const void* sample) = 0;
  virtual int matched() const = 0;
  virtual bool wait_for_acks(std::chrono::nanoseconds timeout) = 0;
};

using SampleCallback = std::function<void(const void* sample, const SampleInfo& info)>;

class ReaderImpl {
 public:
  virtual ~ReaderImpl() = default;
  virtual int matched() const = 0;
  virtual int alive_writers() const = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::unique_ptr<WriterImpl> create_writer(const TopicSpec& topic, const Qos& qos,
                                                    WriterEvents events) = 0;
  virtual std::unique_ptr<ReaderImpl> create_reader(const TopicSpec& topic, const Qos& qos,
                                                    SampleCallback on_data,
                                                    ReaderEvents events) = 0;
  virtual std::vector<DiscoveredEndpoint> discovered() = 0;
  virtual std::string guid_prefix() = 0;
};

std::unique_ptr<Backend> make_fastdds_backend(const ParticipantConfig& config);
std::unique_ptr<Backend> make_cyclonedds_backend(const ParticipantConfig& config);

// The type name each vendor's generated code registers (they must match for interop).
std::string fastdds_type_name(msg::MessageKind kind);
std::string cyclonedds_type_name(msg::MessageKind kind);

bool wait_until(const std::function<bool()>& done, std::chrono::nanoseconds timeout);
void check_kind(const TopicSpec& topic, msg::MessageKind kind, const char* type_name);

}  // namespace detail

template <msg::Message T>
class Writer {
 public:
  explicit Writer(std::unique_ptr<detail::WriterImpl> impl) : impl_(std::move(impl)) {}
  // Publishes one sample; no heap allocation in the project's code on this path.
  void write(const T& sample) { impl_->write(&sample); }
  int matched_count() const { return impl_->matched(); }
  // Reliable topics: waits until every matched reliable reader has acknowledged every sample
  // written so far (true), or the timeout passed (false). Immediate without such readers.
  bool wait_for_acks(std::chrono::nanoseconds timeout) { return impl_->wait_for_acks(timeout); }
  // Waits until at least `readers` readers are matched; false on timeout.
  bool wait_for_match(std::chrono::nanoseconds timeout, int readers = 1) const {
    return detail::wait_until([&] { return impl_->matched() >= readers; }, timeout);
  }

 private:
  std::unique_ptr<detail::WriterImpl> impl_;
};

template <msg::Message T>
class Reader {
 public:
  explicit Reader(std::unique_ptr<detail::ReaderImpl> impl) : impl_(std::move(impl)) {}
  int matched_count() const { return impl_->matched(); }
  int alive_writers() const { return impl_->alive_writers(); }
  bool wait_for_match(std::chrono::nanoseconds timeout, int writers = 1) const {
    return detail::wait_until([&] { return impl_->matched() >= writers; }, timeout);
  }

 private:
  std::unique_ptr<detail::ReaderImpl> impl_;
};

class Participant {
 public:
  // Creates the participant on the configured vendor; throws TransportError on failure.
  static std::unique_ptr<Participant> create(const ParticipantConfig& config);

  const ParticipantConfig& config() const { return config_; }

  // QoS comes from the topic table for the participant's loop mode unless `qos` overrides it.
  template <msg::Message T>
  std::unique_ptr<Writer<T>> writer(TopicId topic, WriterEvents events = {},
                                    std::optional<Qos> qos = std::nullopt) {
    const TopicSpec& spec = topic_spec(topic);
    detail::check_kind(spec, msg::MessageTraits<T>::kind, msg::MessageTraits<T>::name);
    return std::make_unique<Writer<T>>(
        backend_->create_writer(spec, qos ? *qos : qos_of(topic), std::move(events)));
  }

  template <msg::Message T>
  std::unique_ptr<Reader<T>> reader(TopicId topic, ReaderCallbacks<T> callbacks,
                                    std::optional<Qos> qos = std::nullopt) {
    const TopicSpec& spec = topic_spec(topic);
    detail::check_kind(spec, msg::MessageTraits<T>::kind, msg::MessageTraits<T>::name);
    detail::SampleCallback on_data;
    if (callbacks.on_data_info) {
      on_data = [f = std::move(callbacks.on_data_info)](const void* p, const SampleInfo& i) {
        f(*static_cast<const T*>(p), i);
      };
    } else if (callbacks.on_data) {
      on_data = [f = std::move(callbacks.on_data)](const void* p, const SampleInfo&) {
        f(*static_cast<const T*>(p));
      };
    }
    return std::make_unique<Reader<T>>(backend_->create_reader(
        spec, qos ? *qos : qos_of(topic), std::move(on_data), std::move(callbacks.events)));
  }

  // Endpoints of other participants (and this one) seen on the domain so far.
  std::vector<DiscoveredEndpoint> discovered() { return backend_->discovered(); }

  // This participant's RTPS GUID prefix, 24 hex digits. Under DDS Security its first 6 bytes
  // derive from the identity certificate's subject (docs/security.md, "Who starts the handshake").
  std::string guid_prefix() { return backend_->guid_prefix(); }

  Qos qos_of(TopicId topic) const { return topic_qos(topic, config_.mode, config_.control_period); }

 private:
  Participant(ParticipantConfig config, std::unique_ptr<detail::Backend> backend)
      : config_(std::move(config)), backend_(std::move(backend)) {}
  ParticipantConfig config_;
  std::unique_ptr<detail::Backend> backend_;
};

}  // namespace amsys::transport
