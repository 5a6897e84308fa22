#pragma once
// Timers for the named phases of a step (DESIGN §4). Reading the system clock can be a system
// call on a virtual machine, so phases count CPU time-stamp ticks and convert them to seconds
// against the steady clock when asked.
#include <x86intrin.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <string_view>

namespace scree {

/// The phases of one step, in order; each is timed.
enum class Phase {
  edits,
  move_walls,
  integrate_positions,
  place_members,
  neighbors,
  pair_forces,
  wall_forces,
  mesh_forces,
  bonds,
  loads,
  local_damping,
  integrate_velocities,
  checks,
  callbacks,
  count
};

/// Human-readable phase names, indexed by Phase.
inline constexpr std::array<std::string_view, static_cast<int>(Phase::count)> kPhaseNames = {
    "edits", "move_walls", "integrate_positions", "place_members",        "neighbors", "pair_forces", "wall_forces", "mesh_forces",
    "bonds", "loads",      "local_damping",       "integrate_velocities", "checks",    "callbacks"};

/// Accumulated ticks per phase, and the calibration that turns them into seconds.
struct PhaseTimes {
  std::array<std::uint64_t, static_cast<int>(Phase::count)> ticks{};
  std::uint64_t tsc0 = __rdtsc();
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  /// Seconds spent in a phase so far.
  double seconds(Phase p) const {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double per_tick = wall > 0 ? wall / static_cast<double>(__rdtsc() - tsc0) : 0.0;
    return per_tick * static_cast<double>(ticks[static_cast<std::size_t>(p)]);
  }
};

/// Adds the lifetime of the scope to one phase's total.
class ScopedPhase {
 public:
  ScopedPhase(PhaseTimes& times, Phase phase) : times_(times), phase_(phase), t0_(__rdtsc()) {}
  ~ScopedPhase() { times_.ticks[static_cast<std::size_t>(phase_)] += __rdtsc() - t0_; }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimes& times_;
  Phase phase_;
  std::uint64_t t0_;
};

}  // namespace scree
