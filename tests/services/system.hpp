#pragma once
// The five services as real processes on one domain, for the services tests.
#include <deque>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "../transport/process.hpp"

namespace amsys::test {

struct Vendors {
  std::string plant = "fastdds", estimator = "fastdds", planner = "fastdds", controller = "fastdds",
              supervisor = "fastdds";
  std::vector<std::string> plant_args{};  // extra arguments of the plant
  std::vector<std::string> all_args{};    // extra arguments of every service (e.g. --security)
};

inline std::string scenario_path(const std::string& name) {
  return std::string(AMSYS_SOURCE_DIR) + "/" + name;
}

class System {
 public:
  System(int domain, const std::string& mode, const std::string& scenario, const Vendors& v,
         const std::string& log_dir)
      : domain_(domain),
        mode_(mode),
        scenario_(scenario),
        log_dir_(log_dir),
        plant_args_(v.plant_args),
        all_args_(v.all_args) {
    start("estimator", v.estimator, false);
    start("planner", v.planner, true);
    start("controller", v.controller, true);
    start("supervisor", v.supervisor, true);
    start("plant", v.plant, true);
  }
  // (Re)starts one service; its log goes to LOG_DIR/NAME.log (appended on restart).
  void start(const std::string& name, const std::string& vendor, bool with_scenario) {
    std::vector<std::string> args{bin("amsys-" + name),    "--dds",  vendor, "--domain",
                                  std::to_string(domain_), "--mode", mode_};
    if (with_scenario) {
      args.push_back("--scenario");
      args.push_back(scenario_);
    }
    if (mode_ == "realtime") {
      // As the shipped deployments run them: under SCHED_FIFO, so that the test's own observer
      // and the other processes of the machine do not preempt them, and the loop (plant,
      // estimator, controller: one chain, one after the other) on core 1, the planner and the
      // supervisor on core 0, which on this kind of VM wakes threads late more often
      // (docs/benchmarks.md, "Wake-up floor per core").
      args.push_back("--rt-priority");
      args.push_back(kRtPriority);
      args.push_back("--cpu");
      args.push_back(name == "supervisor" || name == "planner" ? "0" : "1");
    }
    if (name == "plant") args.insert(args.end(), plant_args_.begin(), plant_args_.end());
    args.insert(args.end(), all_args_.begin(), all_args_.end());
    const std::string log = log_dir_ + "/" + name + (restarts_++ > 4 ? "-restart" : "") + ".log";
    logs_[index(name)] = log;
    children_[index(name)] = std::make_unique<Child>(args, log);
  }
  Child& child(const std::string& name) { return *children_[index(name)]; }
  // Whether a service's log has a line containing TEXT.
  bool log_has(const std::string& name, const std::string& text) const {
    return file_has_line(logs_[index(name)], text);
  }
  // The last lines of every service's log, for a failure message.
  std::string log_tails(int lines = 8) const {
    std::string all;
    for (const std::string& log : logs_) {
      if (log.empty()) continue;
      std::ifstream in(log);
      std::deque<std::string> tail;
      for (std::string line; std::getline(in, line);) {
        tail.push_back(line);
        if (static_cast<int>(tail.size()) > lines) tail.pop_front();
      }
      all += "--- " + log + "\n";
      for (const std::string& line : tail) all += line + "\n";
    }
    return all;
  }
  // The plant first, so that it does not see the loop stop behind it (and hold) on the way out.
  void stop_all() {
    if (children_[0]) {
      children_[0]->signal(SIGTERM);
      children_[0]->wait();
    }
    for (auto& c : children_)
      if (c) c->signal(SIGTERM);
    for (auto& c : children_)
      if (c) c->wait();
  }
  ~System() {
    for (auto& c : children_) c.reset();
  }

 private:
  static int index(const std::string& name) {
    const char* names[] = {"plant", "estimator", "planner", "controller", "supervisor"};
    for (int i = 0; i < 5; ++i)
      if (name == names[i]) return i;
    return 0;
  }
  int domain_;
  std::string mode_, scenario_, log_dir_;
  std::vector<std::string> plant_args_;
  std::vector<std::string> all_args_;
  int restarts_ = 0;
  static constexpr const char* kRtPriority = "50";
  std::string logs_[5];
  std::unique_ptr<Child> children_[5];
};

}  // namespace amsys::test
