#include "engine/contact/registry.hpp"

#include "engine/core/error.hpp"

namespace scree {

namespace {
// parameters several models take, in the same words
const ParamSpec kFriction{"friction", "", 0, 1e300, "the smaller of the two materials' friction", "Coulomb friction coefficient"};
const ParamSpec kRolling{"rolling", "", 0, 1e300, "no rolling resistance",
                         "rolling-resistance coefficient: a moment rolling R* |Fn| against rolling"};
const ParamSpec kTermination{"termination", "", 0, 0, "\"overlap\"",
                             "\"overlap\": the contact ends at zero overlap and the dashpot may pull (the restitution mapping is exact); "
                             "\"force\": the normal force is clipped at zero and the contact ends when it reaches zero (higher e, "
                             "LIGGGHTS limitForce on)"};
const ParamSpec kShear{"ks", "N/m", 0, 1e300, "series combination of the two materials' ks", "shear contact stiffness"};
}  // namespace

const std::vector<ContactModelInfo>& contact_models() {
  static const std::vector<ContactModelInfo> rows = {
      {"linear",
       "Cundall-Strack linear springs (thesis eqs. 2.3.1-2.3.4): normal force kn*overlap, incremental shear "
       "force rotated with the contact plane, Coulomb slip; optional normal and shear dashpots given as "
       "critical-damping ratios. The contact ends when the overlap returns to zero (the dashpot may pull) unless "
       "termination = \"force\".",
       {
           {"kn", "N/m", 0, 1e300, "series combination of the two materials' kn", "normal contact stiffness"},
           kShear,
           kFriction,
           {"damping", "", 0, 1e300, "no dashpots",
            "{ viscous = zeta } or { viscous = { normal = zeta_n, shear = zeta_s } }: critical-damping ratios"},
           kTermination,
           kRolling,
       },
       {"kn", "ks", "friction"},
       3},
      {"hertz_mindlin",
       "Hertz normal force (4/3) E* sqrt(R*) overlap^(3/2) (thesis eqs. 2.3.5-2.3.7), Mindlin no-slip tangential "
       "stiffness 8 G* sqrt(R* overlap) on the accumulated tangential displacement, Coulomb slip, and a nonlinear "
       "dashpot 2 sqrt(5/6) |beta| sqrt(S m*) set by the restitution (the EDEM/LIGGGHTS form), exact at every "
       "impact speed because the contact ends at zero overlap (termination = \"force\" clips the force at zero instead: "
       "e then comes out higher, as for the linear model). The critical step is the Rayleigh time.",
       {
           {"restitution", "", 0, 1, "1 (elastic)", "coefficient of restitution e in (0, 1]"},
           kFriction,
           kTermination,
           kRolling,
       },
       {"young", "poisson", "density", "friction"},
       3},
      {"walton_braun",
       "Walton-Braun hysteretic normal force (thesis eqs. 2.3.8-2.3.12, fig. 2.6): loading k1 = kn, unloading "
       "k2 through the residual overlap, reloading along the unloading line until it meets the loading line. "
       "Mode 1: restitution e gives k2 = k1/e^2; mode 2: unload_growth S gives k2 = k1 + S Fmax. Tangential: "
       "the Walton-Braun stiffness law (eq. 2.3.13), ks = ks0 (1 - (F - F')/(mu Fn - F'))^gamma while the force grows "
       "and ks0 (1 - (F' - F)/(mu Fn + F'))^gamma after a reversal at F', reaching mu Fn with zero stiffness.",
       {
           {"restitution", "", 0, 1, "1 (k2 = k1)", "mode 1: coefficient of restitution, k2 = k1/e^2"},
           {"unload_growth", "1/m", 0, 1e300, "mode 1", "mode 2: S in k2 = k1 + S Fmax (thesis eq. 2.3.10)"},
           {"kn", "N/m", 0, 1e300, "series combination of the two materials' kn", "loading stiffness k1"},
           {"ks", "N/m", 0, 1e300, "series combination of the two materials' ks", "initial tangential stiffness ks0"},
           kFriction,
           {"gamma", "", 0, 1, "1/3", "exponent of the tangential stiffness law (eq. 2.3.13); 0 gives the linear Coulomb spring"},
           kRolling,
       },
       {"kn", "ks", "friction"},
       5},
  };
  return rows;
}

std::int32_t contact_model_index(const std::string& name) {
  const auto& rows = contact_models();
  std::string known;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].name == name) return static_cast<std::int32_t>(i);
    known += (i ? ", " : "") + std::string(rows[i].name);
  }
  throw Error("unknown contact model '" + name + "' (registered: " + known + ")");
}

}  // namespace scree
