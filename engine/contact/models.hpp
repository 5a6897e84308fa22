#pragma once
// Dispatch from a pair's model index (its row of the contact-model table) to the model's force
// function.
#include <cstddef>

#include "engine/contact/model_table.hpp"

namespace scree {

namespace table {
// row I's force if the model is I, else the next row's; the last row takes what is left
template <std::size_t I>
[[gnu::always_inline]] inline ContactResult force_of_row(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux* aux) {
  if constexpr (I + 1 < kContactModelCount) {
    if (p.model != static_cast<std::int32_t>(I)) return force_of_row<I + 1>(f, p, h, aux);
  }
  constexpr auto force = kContactModels[I].force;
  return force(f, p, h, aux);
}
}  // namespace table

namespace table {
// row I's lane force if the model is I, else the next row's
template <std::size_t I>
[[gnu::always_inline]] inline void lanes_of_row(std::int32_t model, const FrameOf<Lanes>& f, const ParamsOf<Lanes>& p, V3<Lanes>& shear,
                                                ResultOf<Lanes>& r) {
  if constexpr (I < kContactModelCount) {
    if (model != static_cast<std::int32_t>(I)) return lanes_of_row<I + 1>(model, f, p, shear, r);
    constexpr auto lanes = kContactModels[I].lanes;
    if constexpr (lanes != nullptr) lanes(f, p, shear, r);
  }
}
}  // namespace table

/// Whether a model has a lane form (ContactModelInfo::lanes).
inline bool model_has_lanes(std::int32_t model) {
  return model >= 0 && static_cast<std::size_t>(model) < kContactModelCount && kContactModels[static_cast<std::size_t>(model)].lanes != nullptr;
}

/// The force of four contacts of one model at once (the model must have a lane form).
[[gnu::always_inline]] inline void contact_force_lanes(std::int32_t model, const FrameOf<Lanes>& f, const ParamsOf<Lanes>& p, V3<Lanes>& shear,
                                                       ResultOf<Lanes>& r) {
  table::lanes_of_row<0>(model, f, p, shear, r);
}

/// The force of one contact under its pair's model. `aux` is the contact's extra history,
/// allocated only while some pair uses a model that needs it (ContactModelInfo::needs_aux).
[[gnu::always_inline]] inline ContactResult contact_force(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux* aux) {
  return table::force_of_row<0>(f, p, h, aux);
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
