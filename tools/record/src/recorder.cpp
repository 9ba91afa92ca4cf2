#include "amsys/record/recorder.hpp"

#include <set>
#include <sstream>

#include "amsys/util/errors.hpp"
#include "amsys/util/logging.hpp"
#include "amsys/util/signals.hpp"
#include "amsys/util/system.hpp"

namespace amsys::record {

using namespace amsys::transport;

namespace {

// The recorder takes what the writers offer: no deadline or liveliness demands of its own, and a
// deep history so that a burst does not overwrite samples before the callback has them.
Qos recorder_qos(const Participant& p, TopicId id) {
  Qos q = p.qos_of(id);
  q.deadline = std::chrono::nanoseconds{0};
  q.liveliness_lease = std::chrono::nanoseconds{0};
  if (q.history_depth > 0 && q.history_depth < 256) q.history_depth = 256;
  return q;
}

bool layout_topic(TopicId id) {
  for (const char* name : kSimLayoutTopics) {
    if (*find_topic(name) == id) return true;
  }
  return false;
}

}  // namespace

std::vector<TopicId> parse_topics(const std::string& list) {
  std::vector<TopicId> out;
  if (list.empty()) {
    for (const TopicSpec& t : all_topics()) out.push_back(t.id);
    return out;
  }
  std::stringstream in(list);
  std::string name;
  std::set<TopicId> seen;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    const auto id = find_topic(name);
    if (!id) throw UsageError("--topics: unknown topic '" + name + "' (see amsys-topic list)");
    if (seen.insert(*id).second) out.push_back(*id);
  }
  if (out.empty()) throw UsageError("--topics: no topic named");
  return out;
}

std::string topic_file_name(const TopicSpec& topic) {
  std::string name(topic.name);
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  return name + ".csv";
}

TopicRecorder::TopicRecorder(Participant& participant, const std::vector<TopicId>& chosen,
                             const std::string& dir, SimLayoutWriter* layout,
                             std::optional<TopicId> held_back)
    : participant_(participant), wanted_(chosen.begin(), chosen.end()), dir_(dir), layout_(layout) {
  std::set<TopicId> readers_for = wanted_;
  if (layout != nullptr) {
    for (const char* name : kSimLayoutTopics) readers_for.insert(*find_topic(name));
  }
  if (held_back && readers_for.count(*held_back) != 0) held_back_ = held_back;
  for (TopicId id : readers_for) {
    if (held_back_ && id == *held_back_) continue;
    msg::visit_kind(topic_spec(id).kind, [&]<class T>() {
      add_reader<T>(participant, id, wanted_.count(id) != 0, dir, layout);
    });
  }
}

std::vector<std::string> TopicRecorder::topics_without_writer() const {
  std::vector<std::string> out;
  for (const Match& m : matches_) {
    if (m.writers() == 0) out.push_back(m.topic);
  }
  return out;
}

void TopicRecorder::open_held_back() {
  if (!held_back_) return;
  const TopicId id = *held_back_;
  held_back_.reset();
  msg::visit_kind(topic_spec(id).kind, [&]<class T>() {
    add_reader<T>(participant_, id, wanted_.count(id) != 0, dir_, layout_);
  });
}

template <class T>
void TopicRecorder::add_reader(Participant& participant, TopicId id, bool with_file,
                               const std::string& dir, SimLayoutWriter* layout) {
  const TopicSpec& spec = topic_spec(id);
  TopicCsv<T>* file = nullptr;
  if (with_file) {
    auto f = std::make_unique<TopicCsv<T>>(dir + "/" + topic_file_name(spec));
    file = f.get();
    files_.push_back(std::move(f));
  }
  auto on_data = [this, file, layout](const T& m) {
    const std::int64_t now = util::monotonic_ns();
    try {
      if (file != nullptr) file->write(m, now);
      if constexpr (requires { layout->on(m); }) {
        if (layout != nullptr) layout->on(m);
      }
    } catch (const std::exception& e) {
      fail(e.what());
    }
  };
  // Logged so that a launcher or a test knows when the recorder sees a writer.
  ReaderEvents events;
  events.on_matched = [name = std::string(spec.name)](int writers) {
    spdlog::info("{}: {} writer(s) matched", name, writers);
  };
  auto reader = std::shared_ptr<Reader<T>>(participant.reader<T>(
      id, {.on_data = on_data, .events = events}, recorder_qos(participant, id)));
  if (layout_topic(id)) {
    matches_.push_back({std::string(spec.name), [r = reader.get()] { return r->matched_count(); }});
  }
  readers_.push_back(std::move(reader));
}

void TopicRecorder::flush_files() {
  for (auto& f : files_) {
    try {
      f->flush();
    } catch (const std::exception& e) {
      fail(e.what());
    }
  }
}

void TopicRecorder::stop_files() {
  for (auto& f : files_) f->stop();
}

void TopicRecorder::close_readers() {
  matches_.clear();
  readers_.clear();
}

void TopicRecorder::log_rows() const {
  for (const auto& f : files_) {
    spdlog::info(
        "{}: {} rows (every sample received before the stop); {} received after it, not "
        "written",
        f->path(), f->rows(), f->after_stop());
  }
}

std::string TopicRecorder::failure() const {
  std::lock_guard lock(failure_mutex_);
  return failure_;
}

void TopicRecorder::fail(const std::string& what) {
  {
    std::lock_guard lock(failure_mutex_);
    if (failure_.empty()) failure_ = what;
  }
  util::request_shutdown();
}

}  // namespace amsys::record
