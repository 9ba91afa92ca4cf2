#include "amsys/util/system.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <stdexcept>
#include <thread>

namespace amsys::util {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::int64_t wall_clock_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void pin_to_cpu(int core) {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (core < 0 || (cores > 0 && core >= cores)) {
    throw std::runtime_error("cannot pin to CPU " + std::to_string(core) + ": this machine has " +
                             std::to_string(cores) + " cores");
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(core, &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (rc != 0) {
    throw std::runtime_error("cannot pin to CPU " + std::to_string(core) + ": " +
                             std::strerror(rc));
  }
}

bool try_realtime_priority(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
}

bool try_lock_memory(std::string& why) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return true;
  why = std::strerror(errno);
  return false;
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? std::string(value) : fallback;
}

}  // namespace amsys::util
