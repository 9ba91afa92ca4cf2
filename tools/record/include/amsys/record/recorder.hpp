#pragma once
// The readers of a recording: one CSV per chosen topic (amsys/record/topic_csv.hpp) and, when a
// SimLayoutWriter is given, the topics it is assembled from fed to it too.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "amsys/record/sim_layout.hpp"
#include "amsys/record/topic_csv.hpp"
#include "amsys/transport/transport.hpp"

namespace amsys::record {

// --topics: comma-separated short names (as amsys-topic spells them), each recorded once in the
// order given; empty: every topic. Throws UsageError on an unknown name or an empty list.
std::vector<transport::TopicId> parse_topics(const std::string& list);

// DIR/amsys_measurement.csv for amsys/measurement: the topic's DDS name, '/' made '_'.
std::string topic_file_name(const transport::TopicSpec& topic);

class TopicRecorder {
 public:
  // Creates the CSV files in `dir` and the readers on `participant`; both must outlive this.
  // `held_back`, if given, is a topic whose reader open_held_back() creates later (lockstep: the
  // truth reader, which the plant waits for, appears only once every other reader has a writer).
  TopicRecorder(transport::Participant& participant, const std::vector<transport::TopicId>& chosen,
                const std::string& dir, SimLayoutWriter* layout,
                std::optional<transport::TopicId> held_back = {});
  TopicRecorder(const TopicRecorder&) = delete;
  TopicRecorder& operator=(const TopicRecorder&) = delete;

  std::size_t file_count() const { return files_.size(); }
  // The topics of the sim layout (DDS names) whose reader has no writer matched yet.
  std::vector<std::string> topics_without_writer() const;
  // Creates the held-back reader (nothing when there is none, or it is open already).
  void open_held_back();
  // Writes out every CSV's whole rows so far; the files stay open.
  void flush_files();
  // Stops taking samples and writes out every CSV: after this no callback touches a file.
  void stop_files();
  // Deletes the readers: after this no callback runs.
  void close_readers();
  // One log line a CSV with its row count.
  void log_rows() const;
  // The first error a callback met, which also requested shutdown; empty when none.
  std::string failure() const;

 private:
  template <class T>
  void add_reader(transport::Participant& participant, transport::TopicId id, bool with_file,
                  const std::string& dir, SimLayoutWriter* layout);
  void fail(const std::string& what);

  transport::Participant& participant_;
  std::set<transport::TopicId> wanted_;
  std::string dir_;
  SimLayoutWriter* layout_;
  std::optional<transport::TopicId> held_back_;
  struct Match {
    std::string topic;
    std::function<int()> writers;
  };
  std::vector<Match> matches_;

  mutable std::mutex failure_mutex_;
  std::string failure_;
  std::vector<std::unique_ptr<TopicFile>> files_;
  std::vector<std::shared_ptr<void>> readers_;  // declared last: they go before what they feed
};

}  // namespace amsys::record
