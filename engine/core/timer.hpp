#pragma once
// Wall-clock timers for the named phases of a step (DESIGN §4).
#include <array>
#include <chrono>
#include <string_view>

namespace scree {

/// The phases of one step, in order; each is timed.
enum class Phase { edits, integrate_positions, neighbors, contact_forces, gather, integrate_velocities, checks, callbacks, count };

/// Human-readable phase names, indexed by Phase.
inline constexpr std::array<std::string_view, static_cast<int>(Phase::count)> kPhaseNames = {
    "edits", "integrate_positions", "neighbors", "contact_forces", "gather", "integrate_velocities", "checks", "callbacks"};

/// Accumulated seconds per phase (estimated from sampled steps).
struct PhaseTimes {
  std::array<double, static_cast<int>(Phase::count)> seconds{};
};

/// Adds the lifetime of the scope, times `weight`, to one phase's total. Reading the clock can be
/// a system call on virtual machines, so the World times one step in kSampleEvery and weights it.
class ScopedPhase {
 public:
  static constexpr int kSampleEvery = 64;
  ScopedPhase(PhaseTimes& times, Phase phase, bool enabled = true)
      : times_(times), phase_(phase), enabled_(enabled), t0_(enabled ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{}) {}
  ~ScopedPhase() {
    if (enabled_)
      times_.seconds[static_cast<int>(phase_)] +=
          kSampleEvery * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimes& times_;
  Phase phase_;
  bool enabled_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace scree
