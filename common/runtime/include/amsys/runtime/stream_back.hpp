#pragma once
// Whether a stream numbered by sequence has gone back (docs/reliability.md, "A stream that goes
// back"). A sample numbered at or below the newest taken is old (a re-send, a reordered or stale
// one) and is not taken; but kRun such samples in a row, each numbered above the one before, are
// a stream of their own: a restarted plant counting from 0 again, or the real plant after a
// foreign sample numbered far ahead. That one is then followed.

#include <cstdint>

namespace amsys::runtime {

class StreamBack {
 public:
  static constexpr int kRun = 5;

  // An old sample `seq`: true when it completes a run of kRun (the stream went back: take it, and
  // the run starts again).
  bool old(std::uint64_t seq) {
    run_ = run_ > 0 && seq > last_ ? run_ + 1 : 1;
    last_ = seq;
    if (run_ < kRun) return false;
    run_ = 0;
    ++times_;
    return true;
  }
  // A new sample was taken: any run is over.
  void taken() { run_ = 0; }
  std::uint64_t times() const { return times_; }

 private:
  int run_ = 0;
  std::uint64_t last_ = 0;
  std::uint64_t times_ = 0;
};

}  // namespace amsys::runtime
