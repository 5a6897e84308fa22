#pragma once
// The contact-model table: one row per model. A row names the model's force function, the
// w:contact parameters it takes, the per-contact history it keeps, the material properties it
// reads and their checks, and its critical-step rule. Everything model-specific is generated from
// these rows (engine/contact/registry.hpp lists what); docs/architecture.md ("Adding a contact
// model") says how to add one.
#include <cmath>
#include <cstddef>
#include <iterator>
#include <string_view>

#include "engine/contact/hertz_mindlin.hpp"
#include "engine/contact/linear.hpp"
#include "engine/contact/registry.hpp"
#include "engine/contact/walton_braun.hpp"

namespace scree {

namespace table {

// the force functions in the table's one signature
template <ContactResult (*F)(const ContactFrame&, const PairParams&, ContactHistory&)>
[[gnu::always_inline]] inline ContactResult without_aux(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux*) {
  return F(f, p, h);
}
template <ContactResult (*F)(const ContactFrame&, const PairParams&, ContactHistory&, ContactAux&)>
[[gnu::always_inline]] inline ContactResult with_aux(const ContactFrame& f, const PairParams& p, ContactHistory& h, ContactAux* aux) {
  return F(f, p, h, *aux);
}

// ---- the w:contact parameters, in documentation order (also their order in a checkpoint: a
// change here needs a new io::kCheckpointVersion)

inline constexpr ContactParam kKn{"kn",
                                  "N/m",
                                  ParamKind::number,
                                  0,
                                  kInf,
                                  true,
                                  false,
                                  "normal contact stiffness",
                                  &ContactSpec::kn,
                                  nullptr,
                                  nullptr,
                                  nullptr,
                                  {},
                                  [](const ContactSpec& s, PairParams& p) {
                                    if (s.kn) p.kn = *s.kn;
                                  }};
inline constexpr ContactParam kKs{"ks",
                                  "N/m",
                                  ParamKind::number,
                                  0,
                                  kInf,
                                  true,
                                  false,
                                  "shear contact stiffness",
                                  &ContactSpec::ks,
                                  nullptr,
                                  nullptr,
                                  nullptr,
                                  {},
                                  [](const ContactSpec& s, PairParams& p) {
                                    if (s.ks) p.ks = *s.ks;
                                  }};
inline constexpr ContactParam kFriction{"friction",
                                        "",
                                        ParamKind::number,
                                        0,
                                        kInf,
                                        false,
                                        false,
                                        "Coulomb friction coefficient",
                                        &ContactSpec::friction,
                                        nullptr,
                                        nullptr,
                                        nullptr,
                                        {},
                                        [](const ContactSpec& s, PairParams& p) {
                                          if (s.friction) p.mu = *s.friction;
                                        }};
inline constexpr ContactParam kDamping{"damping",
                                       "",
                                       ParamKind::ratios,
                                       0,
                                       1,
                                       false,
                                       false,
                                       "{ viscous = zeta } or { viscous = { normal = zeta_n, shear = zeta_s } }: critical-damping ratios",
                                       nullptr,
                                       &ContactSpec::damping_normal,
                                       &ContactSpec::damping_shear,
                                       nullptr,
                                       {},
                                       [](const ContactSpec& s, PairParams& p) {
                                         p.zeta_n = s.damping_normal;
                                         p.zeta_s = s.damping_shear;
                                       }};
inline constexpr ContactParam kRestitution{"restitution",
                                           "",
                                           ParamKind::number,
                                           0,
                                           1,
                                           true,
                                           false,
                                           "coefficient of restitution",
                                           &ContactSpec::restitution,
                                           nullptr,
                                           nullptr,
                                           nullptr,
                                           {},
                                           [](const ContactSpec& s, PairParams& p) {
                                             if (s.restitution) p.wb_ratio = 1.0 / (*s.restitution * *s.restitution);
                                             if (s.restitution && *s.restitution < 1) {
                                               const double le = std::log(*s.restitution);
                                               p.beta = le / std::sqrt(le * le + kPi * kPi);
                                             }
                                           }};
inline constexpr ContactParam kRolling{"rolling",
                                       "",
                                       ParamKind::number,
                                       0,
                                       kInf,
                                       false,
                                       false,
                                       "rolling-resistance coefficient mu_r: a constant torque mu_r R* |Fn| against rolling",
                                       nullptr,
                                       &ContactSpec::rolling,
                                       nullptr,
                                       nullptr,
                                       {},
                                       [](const ContactSpec& s, PairParams& p) { p.mu_roll = s.rolling; }};
inline constexpr ContactParam kUnloadGrowth{"unload_growth",
                                            "1/m",
                                            ParamKind::number,
                                            0,
                                            kInf,
                                            true,
                                            false,
                                            "mode 2: S in k2 = k1 + S Fmax",
                                            &ContactSpec::unload_growth,
                                            nullptr,
                                            nullptr,
                                            nullptr,
                                            {},
                                            [](const ContactSpec& s, PairParams& p) {
                                              if (s.unload_growth) p.wb_growth = *s.unload_growth;
                                            }};
inline constexpr ContactParam kGamma{"gamma",
                                     "",
                                     ParamKind::number,
                                     0,
                                     1,
                                     false,
                                     false,
                                     "exponent of the tangential stiffness law, thesis eq. 2.3.13",
                                     &ContactSpec::gamma,
                                     nullptr,
                                     nullptr,
                                     nullptr,
                                     {},
                                     [](const ContactSpec& s, PairParams& p) {
                                       if (s.gamma) p.wb_gamma = *s.gamma;
                                     }};
inline constexpr ContactParam kTermination{
    "termination",
    "",
    ParamKind::choice,
    0,
    0,
    false,
    false,
    "\"overlap\" (default) or \"force\": a dashpot contact ends at zero overlap, or at zero normal force (clipped)",
    nullptr,
    nullptr,
    nullptr,
    &ContactSpec::end_at_zero_force,
    {"overlap", "force"},
    [](const ContactSpec& s, PairParams& p) { p.clip_normal = s.end_at_zero_force; }};

inline constexpr const ContactParam* kParams[] = {&kKn,      &kKs,           &kFriction, &kDamping,    &kRestitution,
                                                  &kRolling, &kUnloadGrowth, &kGamma,    &kTermination};

// ---- material properties, with their checks

inline constexpr MaterialInput kReadKn{"kn", "kn", nullptr};
inline constexpr MaterialInput kReadKs{"ks", "ks", nullptr};
inline constexpr MaterialInput kReadFriction{"friction", "friction", nullptr};
inline constexpr MaterialInput kReadDensity{"density", "density", nullptr};
inline constexpr MaterialInput kReadYoung{"young", "young", [](const Material& m) { return m.young > 0; }};
inline constexpr MaterialInput kReadPoisson{"poisson", "poisson in [0, 0.5)", [](const Material& m) { return m.poisson >= 0 && m.poisson < 0.5; }};

// ---- the models' parameters, in the words of each model

// parameters several models take, in the same words
inline constexpr ParamSpec kTakesFriction{&kFriction, "the smaller of the two materials' friction", "Coulomb friction coefficient"};
inline constexpr ParamSpec kTakesRolling{&kRolling, "no rolling resistance",
                                         "rolling-resistance coefficient: a moment rolling R* |Fn| against rolling"};
inline constexpr ParamSpec kTakesTermination{&kTermination, "\"overlap\"",
                                             "\"overlap\": the contact ends at zero overlap and the dashpot may pull (the restitution mapping "
                                             "is exact); \"force\": the normal force is clipped at zero and the contact ends when it "
                                             "reaches zero (higher e, LIGGGHTS limitForce on)"};
inline constexpr ParamSpec kTakesShear{&kKs, "series combination of the two materials' ks", "shear contact stiffness"};

inline constexpr ParamSpec kLinearParams[] = {
    {&kKn, "series combination of the two materials' kn", "normal contact stiffness"},
    kTakesShear,
    kTakesFriction,
    {&kDamping, "no dashpots", "{ viscous = zeta } or { viscous = { normal = zeta_n, shear = zeta_s } }: critical-damping ratios"},
    kTakesTermination,
    kTakesRolling,
};
inline constexpr MaterialInput kLinearReads[] = {kReadKn, kReadKs, kReadFriction};

inline constexpr ParamSpec kHertzMindlinParams[] = {
    {&kRestitution, "1 (elastic)", "coefficient of restitution e in (0, 1]"},
    kTakesFriction,
    kTakesTermination,
    kTakesRolling,
};
inline constexpr MaterialInput kHertzMindlinReads[] = {kReadYoung, kReadPoisson, kReadDensity, kReadFriction};

inline constexpr ParamSpec kWaltonBraunParams[] = {
    {&kRestitution, "1 (k2 = k1)", "mode 1: coefficient of restitution, k2 = k1/e^2"},
    {&kUnloadGrowth, "mode 1", "mode 2: S in k2 = k1 + S Fmax (thesis eq. 2.3.10)"},
    {&kKn, "series combination of the two materials' kn", "loading stiffness k1"},
    {&kKs, "series combination of the two materials' ks", "initial tangential stiffness ks0"},
    kTakesFriction,
    {&kGamma, "1/3", "exponent of the tangential stiffness law (eq. 2.3.13); 0 gives the linear Coulomb spring"},
    kTakesRolling,
};
inline constexpr MaterialInput kWaltonBraunReads[] = {kReadKn, kReadKs, kReadFriction};

}  // namespace table

/// The contact models, one row each; the index is the model index of PairParams, and row 0 is the
/// model of a pair with no w:contact entry (ContactSpec's default).
inline constexpr ContactModelInfo kContactModels[] = {
    {.name = "linear",
     .doc = "Cundall-Strack linear springs (thesis eqs. 2.3.1-2.3.4): normal force kn*overlap, incremental shear "
            "force rotated with the contact plane, Coulomb slip; optional normal and shear dashpots given as "
            "critical-damping ratios. The contact ends when the overlap returns to zero (the dashpot may pull) unless "
            "termination = \"force\".",
     .force = table::without_aux<linear_force>,
     .lanes = linear_lanes<Lanes>,
     .params = table::kLinearParams,
     .needs_aux = false,
     .reads = table::kLinearReads,
     .needs_stiffness = true,
     .stiffening = nullptr,
     .ball_step = nullptr,
     .conflict = nullptr},
    {.name = "hertz_mindlin",
     .doc = "Hertz normal force (4/3) E* sqrt(R*) overlap^(3/2) (thesis eqs. 2.3.5-2.3.7), Mindlin no-slip tangential "
            "stiffness 8 G* sqrt(R* overlap) on the accumulated tangential displacement, Coulomb slip, and a nonlinear "
            "dashpot 2 sqrt(5/6) |beta| sqrt(S m*) set by the restitution (the EDEM/LIGGGHTS form), exact at every "
            "impact speed because the contact ends at zero overlap (termination = \"force\" clips the force at zero instead: "
            "e then comes out higher, as for the linear model). The critical step is the Rayleigh time.",
     .force = table::without_aux<hertz_mindlin_force>,
     .lanes = hertz_mindlin_lanes<Lanes>,
     .params = table::kHertzMindlinParams,
     .needs_aux = false,
     .reads = table::kHertzMindlinReads,
     .needs_stiffness = false,
     .stiffening = nullptr,
     .ball_step = hertz_mindlin_rayleigh_time,
     .conflict = nullptr},
    {.name = "walton_braun",
     .doc = "Walton-Braun hysteretic normal force (thesis eqs. 2.3.8-2.3.12, fig. 2.6): loading k1 = kn, unloading "
            "k2 through the residual overlap, reloading along the unloading line until it meets the loading line. "
            "Mode 1: restitution e gives k2 = k1/e^2; mode 2: unload_growth S gives k2 = k1 + S Fmax. Tangential: "
            "the Walton-Braun stiffness law (eq. 2.3.13), ks = ks0 (1 - (F - F')/(mu Fn - F'))^gamma while the force grows "
            "and ks0 (1 - (F' - F)/(mu Fn + F'))^gamma after a reversal at F', reaching mu Fn with zero stiffness.",
     .force = table::with_aux<walton_braun_force>,
     .lanes = nullptr,
     .params = table::kWaltonBraunParams,
     .needs_aux = true,
     .reads = table::kWaltonBraunReads,
     .needs_stiffness = true,
     .stiffening = walton_braun_stiffening,
     .ball_step = nullptr,
     .conflict = walton_braun_conflict},
};

inline constexpr std::size_t kContactModelCount = std::size(kContactModels);

namespace table {

// every row takes parameters of the list, each once
constexpr bool rows_take_listed_params() {
  for (const ContactModelInfo& m : kContactModels) {
    for (std::size_t i = 0; i < m.params.size(); ++i) {
      bool listed = false;
      for (const ContactParam* p : kParams) listed = listed || p == m.params[i].param;
      if (!listed) return false;
      for (std::size_t j = 0; j < i; ++j)
        if (m.params[j].param == m.params[i].param) return false;
    }
  }
  return true;
}

// each parameter names the field of its kind, and keys are unique
constexpr bool params_consistent() {
  for (std::size_t i = 0; i < std::size(kParams); ++i) {
    const ContactParam& p = *kParams[i];
    const bool number = (p.opt != nullptr) != (p.value != nullptr) && !p.value2 && !p.flag;
    const bool ratios = !p.opt && p.value && p.value2 && !p.flag;
    const bool choice = !p.opt && !p.value && !p.value2 && p.flag && !p.choices[0].empty() && !p.choices[1].empty();
    if (!p.resolve) return false;
    if (p.kind == ParamKind::number && !number) return false;
    if (p.kind == ParamKind::ratios && !ratios) return false;
    if (p.kind == ParamKind::choice && !choice) return false;
    for (std::size_t j = 0; j < i; ++j)
      if (kParams[j]->key == p.key) return false;
  }
  return true;
}

static_assert(rows_take_listed_params(), "a model takes a parameter missing from table::kParams, or one twice");
static_assert(params_consistent(), "a parameter's field does not match its kind, or two share a key");
static_assert(kContactModels[0].name == kDefaultContactModel, "row 0 is ContactSpec's default model");
static_assert(kContactModelCount <= 32, "the critical step keeps the ball rules of a material in 32 bits");

}  // namespace table

}  // namespace scree
