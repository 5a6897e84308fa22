#pragma once
// Dispatch from a pair's model index (its registry row) to the model's force function.
#include "engine/contact/hertz_mindlin.hpp"
#include "engine/contact/linear.hpp"
#include "engine/contact/walton_braun.hpp"

namespace scree {

/// Model indices, in registry order (engine/contact/registry.cpp).
enum ContactModelId : std::int32_t { kModelLinear = 0, kModelHertzMindlin = 1, kModelWaltonBraun = 2 };

/// The force of one contact under its pair's model. `aux` is the contact's extra history,
/// allocated only while some pair uses a model that needs it (walton_braun).
[[gnu::always_inline]] inline ContactResult contact_force(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux* aux) {
  if (p.model == kModelHertzMindlin) return hertz_mindlin_force(f, p, h);
  if (p.model == kModelWaltonBraun) return walton_braun_force(f, p, h, *aux);
  return linear_force(f, p, h);
}

/// Constant-torque rolling resistance (Ai et al. 2011, type A), usable with any model: a
/// moment mu_r R* |Fn| on i against the rolling part of the relative spin w_i - w_j (the
/// twisting part along n is left alone). Returns the moment on i (j gets its opposite) and
/// adds the work it does to the result's friction term.
inline Vec3 rolling_moment(const ContactFrame& f, const PairParams& p, const Vec3& rel_spin, ContactResult& r) {
  const Vec3 roll = rel_spin - rel_spin.dot(f.n) * f.n;
  const double w = roll.norm();
  if (!(w > 0)) return Vec3::Zero();
  const double m = p.mu_roll * f.r_eff * r.normal;
  r.friction_work += m * w * f.dt;
  return (-m / w) * roll;
}

}  // namespace scree
