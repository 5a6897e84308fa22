// The progress line's clock: steps per second and elapsed time of the run under way, from the
// world's progress hook (World::progress: (0, -1) when a w:run or w:solve starts, then (done,
// total) about once a second and at its end). Counted from the run's own steps: a world restored
// from a checkpoint starts with the step count it was saved at.
#pragma once

#include <cstdint>

namespace scree::lua {

class ProgressClock {
 public:
  /// A run starts at wall time `now` (seconds).
  void start(double now) {
    start_ = now_ = now;
    done_ = 0;
  }
  /// The run has taken `done` steps at wall time `now`.
  void tick(std::int64_t done, double now) {
    done_ = done;
    now_ = now;
  }
  /// Seconds since the run started.
  [[nodiscard]] double elapsed() const { return now_ - start_; }
  /// The run's steps per second so far (0 at its start).
  [[nodiscard]] double rate() const {
    const double el = elapsed();
    return el > 0 ? static_cast<double>(done_) / el : 0.0;
  }

 private:
  std::int64_t done_ = 0;
  double start_ = 0, now_ = 0;
};

}  // namespace scree::lua
