#pragma once
// Dispatch from a pair's model index (its registry row) to the model's force function.
#include "engine/contact/hertz_mindlin.hpp"
#include "engine/contact/linear.hpp"

namespace scree {

/// Model indices, in registry order (engine/contact/registry.cpp).
enum ContactModelId : std::int32_t { kModelLinear = 0, kModelHertzMindlin = 1 };

/// The force of one contact under its pair's model.
[[gnu::always_inline]] inline ContactResult contact_force(const ContactFrame& f, const PairParams& p, ContactHistory& h) {
  if (p.model == kModelHertzMindlin) return hertz_mindlin_force(f, p, h);
  return linear_force(f, p, h);
}

}  // namespace scree
