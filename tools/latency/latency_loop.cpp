#include "latency_loop.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "amsys/runtime/loop_latency.hpp"
#include "amsys/transport/transport.hpp"
#include "amsys/util/config.hpp"
#include "amsys/util/errors.hpp"
#include "amsys/util/signals.hpp"
#include "amsys/util/system.hpp"

namespace amsys::latency {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

constexpr std::array<const char*, 5> kServices{"plant", "estimator", "planner", "controller",
                                               "supervisor"};

struct Service {
  std::string name;
  std::string executable;
  std::string dds;
  int core = -1;
  std::vector<std::string> args;
  pid_t pid = -1;
  int status = -1;  // exit status once reaped
};

// The services of a deployment file (the format of deploy/deployments/README.md, a subset of
// YAML): name, executable, dds, core, args; every host must be local.
std::vector<Service> read_deployment(const std::string& file) {
  const util::ConfigNode top = util::ConfigNode::load_file(file);
  const std::string default_dds = top.text_or("dds", "fastdds");
  std::vector<Service> out;
  if (!top.has("services")) top.fail("services", "required: the list of services");
  const util::ConfigNode list(top.raw()["services"], file, "services");
  for (const util::ConfigNode& s : list.items()) {
    Service v;
    v.name = s.text("name");
    v.executable = s.text_or("executable", "amsys-" + v.name);
    v.dds = s.text_or("dds", default_dds);
    v.core = static_cast<int>(s.integer_or("core", -1));
    if (s.text_or("host", "local") != "local") {
      s.fail("host", "amsys-latency loop runs every service on this host");
    }
    if (s.has("args")) {
      for (const YAML::Node& a : s.raw()["args"]) v.args.push_back(a.as<std::string>());
    }
    out.push_back(std::move(v));
  }
  return out;
}

int service_index(const std::string& name) {
  for (std::size_t i = 0; i < kServices.size(); ++i) {
    if (name == kServices[i]) return static_cast<int>(i);
  }
  return -1;
}

std::string fmt_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Starts one service: its own process group, pinned to its core, output to its log file.
void start(Service& s, const std::vector<std::string>& argv, const std::string& log) {
  const pid_t child = fork();
  if (child < 0) throw std::runtime_error("fork failed");
  if (child == 0) {
    setpgid(0, 0);
    if (s.core >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(s.core, &set);
      sched_setaffinity(0, sizeof set, &set);  // as taskset -c CORE: DDS threads inherit it
    }
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    const int null = open("/dev/null", O_RDONLY);
    if (null >= 0) dup2(null, 0);
    std::vector<char*> a;
    for (const std::string& x : argv) a.push_back(const_cast<char*>(x.c_str()));
    a.push_back(nullptr);
    execv(a[0], a.data());
    std::fprintf(stderr, "amsys-latency: cannot run %s\n", a[0]);
    _exit(127);
  }
  s.pid = child;
}

bool reap(Service& s, bool block) {
  if (s.pid < 0 || s.status >= 0) return true;
  int st = 0;
  const pid_t r = waitpid(s.pid, &st, block ? 0 : WNOHANG);
  if (r != s.pid) return false;
  s.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return true;
}

// SIGTERM to every service still running, SIGKILL after 5 s.
void stop_all(std::vector<Service>& services) {
  for (Service& s : services) {
    if (!reap(s, false)) kill(s.pid, SIGTERM);
  }
  const auto end = std::chrono::steady_clock::now() + 5s;
  for (Service& s : services) {
    while (!reap(s, false) && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(20ms);
    }
    if (!reap(s, false)) {
      kill(s.pid, SIGKILL);
      reap(s, true);
    }
  }
}

}  // namespace

void add_loop_options(CLI::App& loop, LoopOptions& o) {
  loop.add_option("--deployment", o.deployment,
                  "deployment file: each service's vendor, core and arguments (default: the five "
                  "services, unpinned, no extra arguments)");
  loop.add_option("--dds", o.dds, "vendor of every service: fastdds or cyclonedds");
  for (std::size_t i = 0; i < kServices.size(); ++i) {
    loop.add_option(std::string("--") + kServices[i] + "-dds", o.service_dds[i],
                    std::string("vendor of the ") + kServices[i] + " (overrides the others)");
  }
  loop.add_option("--duration", o.duration_s,
                  "seconds the plant runs (the figures count from the first command on)")
      ->capture_default_str();
  loop.add_option("--rate", o.rate_hz, "the plant's control rate, Hz")->capture_default_str();
  loop.add_option("--json", o.json_file, "also write the figures as JSON to FILE");
  loop.add_option("--log-dir", o.log_dir,
                  "where the services' logs go (default: a new /tmp folder)");
  loop.add_option("--service-log-level", o.log_level, "the services' --log-level")
      ->capture_default_str();
}

int run_loop(const LoopOptions& o, int domain, const std::string& self) {
  if (!(o.duration_s > 0 && o.duration_s <= 3600)) throw UsageError("--duration: (0, 3600] s");
  if (!(o.rate_hz > 0 && o.rate_hz <= 20000)) throw UsageError("--rate: (0, 20000] Hz");
  if (!o.security.empty() && !fs::is_directory(o.security)) {
    throw UsageError("--security: no such keystore folder: " + o.security +
                     " (make one with amsys-security)");
  }
  std::vector<Service> services;
  if (!o.deployment.empty()) {
    if (!fs::exists(o.deployment)) throw UsageError("--deployment: no such file: " + o.deployment);
    services = read_deployment(o.deployment);
  } else {
    for (const char* n : kServices) {
      Service s;
      s.name = n;
      s.executable = std::string("amsys-") + n;
      services.push_back(std::move(s));
    }
  }
  const fs::path bin = fs::path(self).parent_path();
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  bool have_plant = false;
  for (Service& s : services) {
    const int i = service_index(s.name);
    if (!o.dds.empty()) s.dds = o.dds;
    if (i >= 0 && !o.service_dds[static_cast<std::size_t>(i)].empty()) {
      s.dds = o.service_dds[static_cast<std::size_t>(i)];
    }
    if (s.dds.empty()) s.dds = "fastdds";
    transport::parse_vendor(s.dds);  // a UsageError naming the vendor
    if (s.core >= cores) {
      throw UsageError("service '" + s.name + "': core " + std::to_string(s.core) +
                       ", but this machine has cores 0.." + std::to_string(cores - 1));
    }
    if (s.executable.find('/') == std::string::npos) s.executable = (bin / s.executable).string();
    if (access(s.executable.c_str(), X_OK) != 0) {
      throw UsageError("service '" + s.name + "': " + s.executable + " not found");
    }
    have_plant = have_plant || s.name == "plant";
  }
  if (!have_plant) throw UsageError("the deployment has no service named 'plant'");

  std::string dir = o.log_dir;
  if (dir.empty()) {
    char templ[] = "/tmp/amsys-latency-loop-XXXXXX";
    if (mkdtemp(templ) == nullptr) throw std::runtime_error("cannot create a folder in /tmp");
    dir = templ;
  }
  fs::create_directories(dir);
  const std::string latency_file = dir + "/latency.json";
  fs::remove(latency_file);

  // The plant last, so that its seconds are the loop's.
  std::vector<Service*> order;
  for (Service& s : services) {
    if (s.name != "plant") order.push_back(&s);
  }
  for (Service& s : services) {
    if (s.name == "plant") order.push_back(&s);
  }
  Service* plant = order.back();
  for (Service* s : order) {
    std::vector<std::string> argv{
        s->executable, "--dds",    s->dds,        "--domain", std::to_string(domain),
        "--mode",      "realtime", "--log-level", o.log_level};
    if (s == plant) {
      argv.insert(argv.end(), {"--rate", fmt_number(o.rate_hz), "--duration",
                               fmt_number(o.duration_s), "--latency-out", latency_file});
    }
    if (!o.security.empty()) argv.insert(argv.end(), {"--security", o.security});
    argv.insert(argv.end(), s->args.begin(), s->args.end());
    start(*s, argv, dir + "/" + s->name + ".log");
  }

  // Until the plant is done (it stops after --duration), a signal, or a bound on the wall time.
  const auto end =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(2 * o.duration_s + 30);
  bool failed = false;
  while (!reap(*plant, false)) {
    if (util::shutdown_requested() || std::chrono::steady_clock::now() > end) {
      failed = true;
      break;
    }
    for (Service& s : services) {
      if (&s != plant && reap(s, false)) {
        std::fprintf(stderr, "amsys-latency: %s ended early (exit status %d); see %s/%s.log\n",
                     s.name.c_str(), s.status, dir.c_str(), s.name.c_str());
        failed = true;
      }
    }
    if (failed) break;
    std::this_thread::sleep_for(50ms);
  }
  stop_all(services);
  if (plant->status != 0) {
    std::fprintf(stderr, "amsys-latency: the plant exited with status %d; see %s/plant.log\n",
                 plant->status, dir.c_str());
    return kExitFailure;
  }
  std::ifstream in(latency_file);
  nlohmann::json latency;
  try {
    in >> latency;
  } catch (const nlohmann::json::exception&) {
    std::fprintf(stderr, "amsys-latency: no latency figures in %s\n", latency_file.c_str());
    return kExitFailure;
  }

  std::string vendors;
  for (const Service& s : services) {
    vendors += (vendors.empty() ? "" : ", ") + s.name + " " + s.dds +
               (s.core >= 0 ? " (core " + std::to_string(s.core) + ")" : "");
  }
  std::printf("amsys-latency loop: %s; %.0f Hz, %g s; DDS Security %s; logs %s\n", vendors.c_str(),
              o.rate_hz, o.duration_s,
              o.security.empty() ? "off" : ("on (keystore " + o.security + ")").c_str(),
              dir.c_str());
  std::fputs(runtime::latency_table(latency).c_str(), stdout);
  if (!o.json_file.empty()) {
    nlohmann::json j{{"deployment", o.deployment},
                     {"rate_hz", o.rate_hz},
                     {"duration_s", o.duration_s},
                     {"security", !o.security.empty()},
                     {"latency", latency}};
    for (const Service& s : services) j["services"][s.name] = {{"dds", s.dds}, {"core", s.core}};
    j["latency"].erase("histograms");
    std::ofstream out(o.json_file);
    if (!out) throw std::runtime_error("cannot write " + o.json_file);
    out << j.dump(2) << "\n";
  }
  const bool loop_closed = latency["loop"]["count"].get<std::uint64_t>() > 0;
  if (!loop_closed) std::fprintf(stderr, "amsys-latency: the plant received no command\n");
  return failed || !loop_closed ? kExitFailure : kExitOk;
}

}  // namespace amsys::latency
