#pragma once
// The contact parameters of a material pair: what w:contact gives (ContactSpec) and what the force
// kernel reads once resolved (PairParams).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace scree {

/// The model of a pair with no w:contact entry (row 0 of the contact-model table).
inline constexpr std::string_view kDefaultContactModel = "linear";

/// An explicit pair-table entry (w:contact). Unset values fall back to the materials' own.
struct ContactSpec {
  std::int32_t a = -1, b = -1;  ///< material indices
  std::string model = std::string(kDefaultContactModel);
  std::optional<double> kn, ks, friction;
  double damping_normal = 0;            ///< critical-damping ratio of the normal dashpot
  double damping_shear = 0;             ///< critical-damping ratio of the shear dashpot
  std::optional<double> restitution;    ///< coefficient of restitution (hertz_mindlin)
  double rolling = 0;                   ///< rolling-resistance coefficient mu_r (any model)
  std::optional<double> unload_growth;  ///< Walton-Braun mode 2: k2 = k1 + S Fmax, S in 1/m
  std::optional<double> gamma;          ///< Walton-Braun tangential law exponent (thesis eq. 2.3.13)
  bool end_at_zero_force = false;       ///< termination = "force": Fn clipped at >= 0 (dashpot models)
};

/// The resolved parameters the force kernel reads for one material pair.
struct PairParams {
  std::int32_t model = 0;  ///< index in the contact-model registry
  double kn = 0, ks = 0;   ///< contact stiffnesses, N/m
  double mu = 0;           ///< friction coefficient
  double zeta_n = 0, zeta_s = 0;
  double e_star = 0;            ///< effective modulus 1/E* = (1-v1^2)/E1 + (1-v2^2)/E2, Pa (Hertzian models)
  double g_star = 0;            ///< effective shear modulus 1/G* = (2-v1)/G1 + (2-v2)/G2, Pa
  double beta = 0;              ///< ln e / sqrt(ln^2 e + pi^2) (< 0; 0 when elastic)
  double mu_roll = 0;           ///< rolling resistance: a torque mu_roll R* |Fn| against the relative rolling
  double wb_ratio = 1;          ///< Walton-Braun mode 1: k2 / k1 = 1 / e^2
  double wb_growth = 0;         ///< Walton-Braun mode 2: S of k2 = k1 + S Fmax, 1/m (0: mode 1)
  double wb_gamma = 1.0 / 3.0;  ///< Walton-Braun tangential law: ks = ks0 (1 - ...)^gamma (eq. 2.3.13)
  bool clip_normal = false;     ///< the contact ends when the normal force reaches zero (never pulls)
};

}  // namespace scree
