#include "engine/core/scheduler.hpp"

#include <cmath>

#include "engine/core/error.hpp"
#include "engine/core/types.hpp"

namespace scree {

double Scheduler::next_after(double next, double interval, double now) {
  // step by step while that is short (the times of a schedule as they always were), then in one jump
  for (int k = 0; k < 64 && next <= now; ++k) next += interval;
  if (next <= now) next += interval * (std::floor((now - next) / interval) + 1);
  // an interval below the rounding of `now` (or an overflowing jump): the next step is due
  if (!(next > now) || !std::isfinite(next)) next = std::nextafter(now, kInf);
  return next;
}

int Scheduler::add(const Schedule& s, std::function<void()> fn, std::int64_t step, double time) {
  if (s.steps <= 0 && !(s.time > 0)) throw Error("every: give a positive step count or { time = seconds }");
  Callback c;
  c.when = s;
  c.fn = std::move(fn);
  c.next_step = step + s.steps;
  c.next_time = time + s.time;
  if (matched_ < expected_.size()) {
    const Due& d = expected_[matched_];
    if (d.when.steps == s.steps && d.when.time == s.time) {
      c.next_step = d.next_step;
      c.next_time = d.next_time;
      ++matched_;
    } else {
      expected_.clear();  // registered in another order or with another interval: all start afresh
      matched_ = 0;
    }
  }
  callbacks_.push_back(std::move(c));
  return static_cast<int>(callbacks_.size() - 1);
}

std::vector<Scheduler::Due> Scheduler::due() const {
  std::vector<Due> out;
  out.reserve(callbacks_.size());
  for (const Callback& c : callbacks_) out.push_back(Due{c.when, c.next_step, c.next_time});
  return out;
}

void Scheduler::expect(std::vector<Due> saved) {
  expected_ = std::move(saved);
  matched_ = 0;
}

void Scheduler::run_due(std::int64_t step, double time, double dt) {
  // callbacks may register new callbacks: iterate by index over the ones that existed
  const std::size_t count = callbacks_.size();
  for (std::size_t c = 0; c < count; ++c) {
    bool due = false;
    if (callbacks_[c].when.steps > 0) {
      if (step >= callbacks_[c].next_step) {
        due = true;
        callbacks_[c].next_step = step + callbacks_[c].when.steps;
      }
    } else if (time >= callbacks_[c].next_time - 1e-9 * dt) {
      due = true;
      callbacks_[c].next_time = next_after(callbacks_[c].next_time, callbacks_[c].when.time, time + 1e-9 * dt);
    }
    if (due) {
      auto fn = callbacks_[c].fn;  // the callback may add callbacks (reallocating the vector)
      fn();
    }
  }
}

}  // namespace scree
