#pragma once
// What the Fast DDS and the Cyclone DDS backends share: an endpoint's QoS decided from the topic
// table, the conversion of a message between the project's struct and a vendor's generated type,
// the counts and application callbacks that listener events feed, and the writer, reader and
// Backend built around a vendor's entities. A vendor file keeps only its vendor's calls
// (docs/architecture.md, "Transport API").
//
// A vendor is VendorOf<Participant, Writer, Reader, its type table>:
// - Participant is constructed from a ParticipantConfig and has discovered() and guid_prefix();
// - Writer is constructed from (Participant&, TopicSpec, QosPolicy, WriterListener&); sample() is
//   its one vendor sample, write() writes it, wait_for_acks(timeout) waits for acknowledgments;
// - Reader is constructed from (Participant&, TopicSpec, QosPolicy, ReaderListener&) and hands
//   each valid sample it takes to ReaderListener::sample().
// Writer and Reader report their vendor listener's events to the listener they are given.

#include <atomic>
#include <chrono>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <utility>
#include <vector>

#include "amsys/transport/transport.hpp"

namespace amsys::transport::detail {

// ---- QoS --------------------------------------------------------------------------------------

enum class History : std::uint8_t { keep_last, keep_all };

// An endpoint's QoS, decided once from the topic table's Qos (docs/architecture.md, "QoS table");
// each backend maps every field to its vendor's calls.
struct QosPolicy {
  Reliability reliability = Reliability::reliable;
  History history = History::keep_last;
  int depth = 1;  // keep-last depth; 0 with keep-all
  Durability durability = Durability::volatile_;
  std::optional<std::chrono::nanoseconds> deadline;          // none: no deadline
  std::optional<std::chrono::nanoseconds> liveliness_lease;  // automatic liveliness; none: infinite
  // Reliable writers; none: the backend's default. Cyclone DDS has no such per-writer setting
  // (Qos::heartbeat_period says why).
  std::optional<std::chrono::nanoseconds> heartbeat_period;
};

inline QosPolicy decide_qos(const Qos& qos) {
  const auto given = [](std::chrono::nanoseconds d) -> std::optional<std::chrono::nanoseconds> {
    if (d.count() > 0) return d;
    return std::nullopt;
  };
  const bool keep_last = qos.history_depth > 0;
  return QosPolicy{.reliability = qos.reliability,
                   .history = keep_last ? History::keep_last : History::keep_all,
                   .depth = keep_last ? qos.history_depth : 0,
                   .durability = qos.durability,
                   .deadline = given(qos.deadline),
                   .liveliness_lease = given(qos.liveliness_lease),
                   .heartbeat_period = given(qos.heartbeat_period)};
}

// ---- message conversion -------------------------------------------------------------------------

// One message type's conversions, type-erased for the vendor's type table (indexed by kind).
struct MessageOps {
  void (*to_vendor)(const void* project, void* vendor);
  void (*from_vendor)(const void* vendor, void* project);
  void (*construct_project)(void* storage);
  std::size_t project_size;
};

// The MessageOps of Project and its vendor type, from the vendor's two copy() overloads.
template <class VendorType, class Project, void (*to)(VendorType&, const Project&),
          void (*from)(Project&, const VendorType&)>
constexpr MessageOps message_ops() {
  return {[](const void* p, void* v) {
            to(*static_cast<VendorType*>(v), *static_cast<const Project*>(p));
          },
          [](const void* v, void* p) {
            from(*static_cast<Project*>(p), *static_cast<const VendorType*>(v));
          },
          [](void* p) { new (p) Project{}; }, sizeof(Project)};
}

// Defines copy() both ways between msg::Type and VendorType, field by field: TO_FIELD and
// FROM_FIELD spell one field's copy in the vendor's field access (an AMSYS_MESSAGES expansion).
#define AMSYS_VENDOR_COPY(VendorType, Type, FIELDS, TO_FIELD, FROM_FIELD) \
  [[maybe_unused]] void copy(VendorType& d, const ::amsys::msg::Type& s); \
  [[maybe_unused]] void copy(::amsys::msg::Type& d, const VendorType& s); \
  void copy(VendorType& d, const ::amsys::msg::Type& s) {                 \
    FIELDS(TO_FIELD)                                                      \
  }                                                                       \
  void copy(::amsys::msg::Type& d, const VendorType& s) {                 \
    FIELDS(FROM_FIELD)                                                    \
  }

// ---- listener events ----------------------------------------------------------------------------

// Where a vendor endpoint's listener reports what writers and readers both have: keeps the
// matched count and calls the application's on_matched and on_deadline_missed.
template <class Events>
class EndpointListener {
 public:
  explicit EndpointListener(Events events) : events_(std::move(events)) {}

  void matched(int current_count) {
    matched_.store(current_count);
    if (events_.on_matched) events_.on_matched(current_count);
  }
  void deadline_missed(std::uint64_t total_count) {
    if (events_.on_deadline_missed) events_.on_deadline_missed(total_count);
  }
  int matched_count() const { return matched_.load(); }

 protected:
  Events events_;

 private:
  std::atomic<int> matched_{0};
};

using WriterListener = EndpointListener<WriterEvents>;

// A reader's listener also converts each sample into the one project sample allocated at
// creation, and keeps the alive count.
class ReaderListener : public EndpointListener<ReaderEvents> {
 public:
  ReaderListener(const MessageOps& ops, SampleCallback on_data, ReaderEvents events)
      : EndpointListener(std::move(events)),
        ops_(ops),
        on_data_(std::move(on_data)),
        project_sample_(ops.project_size) {
    ops_.construct_project(project_sample_.data());
  }

  // A valid sample the vendor reader took, in its vendor type.
  void sample(const void* vendor_sample, const SampleInfo& info) {
    if (!on_data_) return;
    ops_.from_vendor(vendor_sample, project_sample_.data());
    on_data_(project_sample_.data(), info);
  }
  void liveliness_changed(int alive_count, int not_alive_count) {
    alive_.store(alive_count);
    if (events_.on_liveliness_changed) events_.on_liveliness_changed(alive_count, not_alive_count);
  }
  int alive_writers() const { return alive_.load(); }

 private:
  const MessageOps& ops_;
  SampleCallback on_data_;
  std::vector<std::byte> project_sample_;  // holds a trivially copyable msg:: struct
  std::atomic<int> alive_{0};
};

// ---- endpoints and backend ----------------------------------------------------------------------

// A vendor from its entities and its type table (an array of structs with a MessageOps `ops`,
// indexed by msg::MessageKind).
template <class VendorParticipant, class VendorWriter, class VendorReader, const auto& types>
struct VendorOf {
  using Participant = VendorParticipant;
  using Writer = VendorWriter;
  using Reader = VendorReader;
  static const MessageOps& ops(msg::MessageKind kind) {
    return types[static_cast<std::size_t>(kind)].ops;
  }
};

template <class V>
concept VendorApi = requires(typename V::Writer& writer, std::chrono::nanoseconds timeout) {
  { V::ops(msg::MessageKind{}) } -> std::same_as<const MessageOps&>;
  { writer.sample() } -> std::same_as<void*>;
  writer.write();
  { writer.wait_for_acks(timeout) } -> std::same_as<bool>;
};

template <VendorApi V>
class WriterOf final : public WriterImpl {
 public:
  WriterOf(std::shared_ptr<typename V::Participant> participant, const TopicSpec& spec,
           const Qos& qos, WriterEvents events)
      : participant_(std::move(participant)),
        ops_(V::ops(spec.kind)),
        listener_(std::move(events)),
        writer_(*participant_, spec, decide_qos(qos), listener_) {}

  void write(const void* sample) override {
    std::lock_guard lock(mutex_);
    ops_.to_vendor(sample, writer_.sample());
    writer_.write();
  }
  int matched() const override { return listener_.matched_count(); }
  bool wait_for_acks(std::chrono::nanoseconds timeout) override {
    return writer_.wait_for_acks(timeout);
  }

 private:
  // Declared before the vendor writer, so they outlive it and the listener calls it makes.
  std::shared_ptr<typename V::Participant> participant_;
  const MessageOps& ops_;
  WriterListener listener_;
  std::mutex mutex_;
  typename V::Writer writer_;
};

template <VendorApi V>
class ReaderOf final : public ReaderImpl {
 public:
  ReaderOf(std::shared_ptr<typename V::Participant> participant, const TopicSpec& spec,
           const Qos& qos, SampleCallback on_data, ReaderEvents events)
      : participant_(std::move(participant)),
        listener_(V::ops(spec.kind), std::move(on_data), std::move(events)),
        reader_(*participant_, spec, decide_qos(qos), listener_) {}

  int matched() const override { return listener_.matched_count(); }
  int alive_writers() const override { return listener_.alive_writers(); }

 private:
  // Declared before the vendor reader, so they outlive it and the listener calls it makes.
  std::shared_ptr<typename V::Participant> participant_;
  ReaderListener listener_;
  typename V::Reader reader_;
};

// Writers and readers share the participant, so destruction order does not matter.
template <VendorApi V>
class BackendOf final : public Backend {
 public:
  explicit BackendOf(const ParticipantConfig& config)
      : participant_(std::make_shared<typename V::Participant>(config)) {}

  std::unique_ptr<WriterImpl> create_writer(const TopicSpec& topic, const Qos& qos,
                                            WriterEvents events) override {
    return std::make_unique<WriterOf<V>>(participant_, topic, qos, std::move(events));
  }
  std::unique_ptr<ReaderImpl> create_reader(const TopicSpec& topic, const Qos& qos,
                                            SampleCallback on_data, ReaderEvents events) override {
    return std::make_unique<ReaderOf<V>>(participant_, topic, qos, std::move(on_data),
                                         std::move(events));
  }
  std::vector<DiscoveredEndpoint> discovered() override { return participant_->discovered(); }
  std::string guid_prefix() override { return participant_->guid_prefix(); }

 private:
  std::shared_ptr<typename V::Participant> participant_;
};

}  // namespace amsys::transport::detail
