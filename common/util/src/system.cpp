#include "amsys/util/system.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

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

bool try_hold_cpu_dma_latency_zero(std::string& why) {
  static int fd = -1;  // left open on purpose: the request lasts as long as the file is open
  if (fd >= 0) return true;
  const int f = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (f < 0) {
    why = std::string("/dev/cpu_dma_latency: ") + std::strerror(errno);
    return false;
  }
  const std::int32_t zero = 0;
  if (write(f, &zero, sizeof zero) != static_cast<ssize_t>(sizeof zero)) {
    why = std::string("/dev/cpu_dma_latency: ") + std::strerror(errno);
    close(f);
    return false;
  }
  fd = f;
  return true;
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? std::string(value) : fallback;
}

}  // namespace amsys::util
