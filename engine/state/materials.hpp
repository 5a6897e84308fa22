#pragma once
// Materials and the per-pair contact table (PFC's contact-model assignment).
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/contact/params.hpp"
#include "engine/core/types.hpp"

namespace scree {

/// The defaults of a material's options, defined once: Material{} starts from them, and the Lua
/// binding (w:material) and its documentation read them from here.
inline constexpr double kDefaultFriction = 0.5;
inline constexpr double kDefaultLocalDamping = 0;

/// Per-material properties. Which ones a contact model reads is in its registry row.
struct Material {
  std::string name;
  double density = 0;                           ///< kg/m^3
  double kn = 0;                                ///< normal stiffness of the material, N/m (series-combined per contact)
  double ks = NAN;                              ///< shear stiffness, N/m; NaN (not given): equal to kn, set by MaterialTable::add
  double friction = kDefaultFriction;           ///< Coulomb coefficient (a pair uses the smaller of the two)
  double local_damping = kDefaultLocalDamping;  ///< PFC local damping alpha (thesis eq. 2.4.1), in [0, 1)
  double young = NAN;                           ///< Young's modulus, Pa (Hertzian models)
  double poisson = NAN;                         ///< Poisson's ratio
  bool rigid = false;                           ///< the built-in "rigid" wall material: infinite stiffness
};

/// Effective modulus of two materials (an infinite modulus acts as rigid); NaN if one is missing.
double effective_young(const Material& a, const Material& b);
/// Effective shear modulus of two materials; NaN if one is missing.
double effective_shear(const Material& a, const Material& b);

/// Series combination k_a k_b / (k_a + k_b), with an infinite stiffness acting as rigid (and
/// without the product's overflow for stiffnesses above 1e154).
inline double series(double ka, double kb) {
  if (std::isinf(ka)) return kb;
  if (std::isinf(kb)) return ka;
  const double product = ka * kb;
  return std::isfinite(product) ? product / (ka + kb) : ka / (1 + ka / kb);
}

/// All materials and the pair table, resolved into a dense matrix.
class MaterialTable {
 public:
  MaterialTable();
  /// Add a material (a shear stiffness not given becomes kn); returns its index. Throws on a duplicate name.
  std::int32_t add(const Material& m);
  /// Index of a material by name, or -1.
  std::int32_t find(const std::string& name) const;
  /// Set (or replace) the pair-table entry for materials a and b.
  void set_contact(const ContactSpec& spec);
  /// Resolved parameters for a pair.
  const PairParams& pair(std::int32_t a, std::int32_t b) const { return dense_[static_cast<std::size_t>(a) * n_ + static_cast<std::size_t>(b)]; }
  /// Number of materials (including the built-in "rigid").
  std::int32_t size() const { return static_cast<std::int32_t>(materials_.size()); }
  const Material& operator[](std::int32_t i) const { return materials_[static_cast<std::size_t>(i)]; }
  Material& mutable_material(std::int32_t i) {
    changed_ = true;
    return materials_[static_cast<std::size_t>(i)];
  }
  const std::vector<ContactSpec>& contacts() const { return specs_; }
  /// Rebuild the dense matrix after edits; cheap, done lazily by the World.
  void resolve();
  bool changed() const { return changed_; }

 private:
  std::vector<Material> materials_;
  std::vector<ContactSpec> specs_;
  std::vector<PairParams> dense_;
  std::size_t n_ = 0;
  bool changed_ = true;
};

}  // namespace scree
