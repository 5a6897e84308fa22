#pragma once
// The scheduler: the callbacks registered with w:every, each due every so many steps or every so
// many simulated seconds, run after a step in registration order (at most once per step). Callbacks are Lua functions
// and are not saved in checkpoints; their schedules are (when each is next due), so that a restored
// world whose callbacks are registered again in the same order continues them on time, bit for bit.
#include <cstdint>
#include <functional>
#include <vector>

namespace scree {

/// A callback schedule: every `steps` steps, or every `time` seconds of simulated time.
struct Schedule {
  std::int64_t steps = 0;
  double time = 0;
};

/// The registered callbacks.
class Scheduler {
 public:
  /// Register a callback at (step, time); returns its index.
  int add(const Schedule& s, std::function<void()> fn, std::int64_t step, double time);
  bool empty() const { return callbacks_.empty(); }
  /// Run the callbacks due at (step, time); `dt` sets the tolerance of the time schedule. Callbacks
  /// added meanwhile wait for the next call.
  void run_due(std::int64_t step, double time, double dt);
  /// The first time of a schedule `next` + k `interval` (k >= 0) later than `now`; a callback due
  /// more often than the steps come runs once per step.
  static double next_after(double next, double interval, double now);

  /// A callback's schedule and when it is next due: what a checkpoint keeps of it.
  struct Due {
    Schedule when;
    std::int64_t next_step = 0;
    double next_time = 0;
  };
  /// The registered callbacks' schedules, in registration order.
  std::vector<Due> due() const;
  /// The schedules of a restored world's callbacks: the k-th callback registered from now on
  /// takes the k-th one's next due step or time when its interval is the same (bit for bit);
  /// at the first that differs, the rest are dropped and every later callback starts afresh.
  void expect(std::vector<Due> saved);

 private:
  struct Callback {
    Schedule when;
    std::function<void()> fn;
    std::int64_t next_step = 0;
    double next_time = 0;
  };
  std::vector<Callback> callbacks_;
  std::vector<Due> expected_;  // saved schedules still waiting for their callbacks (expect())
  std::size_t matched_ = 0;    // how many of expected_ were taken
};

}  // namespace scree
