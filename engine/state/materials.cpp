#include "engine/state/materials.hpp"

#include <algorithm>
#include <cmath>

#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"

namespace scree {

namespace {
double young_term(const Material& m) { return std::isinf(m.young) ? 0.0 : (1 - m.poisson * m.poisson) / m.young; }
double shear_term(const Material& m) {
  if (std::isinf(m.young)) return 0.0;
  const double g = m.young / (2 * (1 + m.poisson));
  return (2 - m.poisson) / g;
}
}  // namespace

double effective_young(const Material& a, const Material& b) { return 1.0 / (young_term(a) + young_term(b)); }
double effective_shear(const Material& a, const Material& b) { return 1.0 / (shear_term(a) + shear_term(b)); }

MaterialTable::MaterialTable() {
  // index 0: the rigid wall material, used by walls given no material
  Material rigid;
  rigid.name = "rigid";
  rigid.kn = kInf;
  rigid.ks = kInf;
  rigid.friction = kInf;
  rigid.young = kInf;
  rigid.poisson = 0;
  rigid.rigid = true;
  materials_.push_back(rigid);
}

std::int32_t MaterialTable::add(const Material& m) {
  if (find(m.name) >= 0) throw Error("material '" + m.name + "' already exists");
  materials_.push_back(m);
  if (std::isnan(m.ks)) materials_.back().ks = m.kn;
  changed_ = true;
  return static_cast<std::int32_t>(materials_.size() - 1);
}

std::int32_t MaterialTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].name == name) return static_cast<std::int32_t>(i);
  return -1;
}

void MaterialTable::set_contact(const ContactSpec& spec) {
  for (auto& s : specs_) {
    if ((s.a == spec.a && s.b == spec.b) || (s.a == spec.b && s.b == spec.a)) {
      s = spec;
      changed_ = true;
      return;
    }
  }
  specs_.push_back(spec);
  changed_ = true;
}

void MaterialTable::resolve() {
  n_ = materials_.size();
  dense_.assign(n_ * n_, PairParams{});
  for (std::size_t a = 0; a < n_; ++a) {
    for (std::size_t b = 0; b < n_; ++b) {
      const Material& ma = materials_[a];
      const Material& mb = materials_[b];
      PairParams p;
      p.model = 0;  // row 0 of the contact-model table
      p.kn = series(ma.kn, mb.kn);
      p.ks = series(ma.ks, mb.ks);
      p.mu = std::min(ma.friction, mb.friction);
      p.e_star = effective_young(ma, mb);
      p.g_star = effective_shear(ma, mb);
      dense_[a * n_ + b] = p;
    }
  }
  for (const ContactSpec& s : specs_) {
    const auto a = static_cast<std::size_t>(s.a), b = static_cast<std::size_t>(s.b);
    PairParams p = dense_[a * n_ + b];
    resolve_contact_spec(s, p);  // the model and its parameters, from the contact-model table
    dense_[a * n_ + b] = p;
    dense_[b * n_ + a] = p;
  }
  changed_ = false;
}

}  // namespace scree
