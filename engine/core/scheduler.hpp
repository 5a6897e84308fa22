#pragma once
// The scheduler: the callbacks registered with w:every, each due every so many steps or every so
// many simulated seconds, run after a step in registration order (at most once per step). Callbacks are Lua functions
// and are not saved in checkpoints.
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

 private:
  struct Callback {
    Schedule when;
    std::function<void()> fn;
    std::int64_t next_step = 0;
    double next_time = 0;
  };
  std::vector<Callback> callbacks_;
};

}  // namespace scree
