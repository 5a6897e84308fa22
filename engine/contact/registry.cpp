#include "engine/contact/registry.hpp"

#include <cmath>
#include <sstream>

#include "engine/contact/model_table.hpp"
#include "engine/core/error.hpp"

namespace scree {

std::span<const ContactModelInfo> contact_models() { return kContactModels; }

std::int32_t contact_model_index(const std::string& name) {
  const auto rows = contact_models();
  std::string known;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].name == name) return static_cast<std::int32_t>(i);
    known += (i ? ", " : "") + std::string(rows[i].name);
  }
  throw Error("unknown contact model '" + name + "' (registered: " + known + ")");
}

std::span<const ContactParam* const> contact_params() { return table::kParams; }

const ContactParam* find_contact_param(std::string_view key) {
  for (const ContactParam* p : contact_params())
    if (p->key == key) return p;
  return nullptr;
}

std::string param_range_text(const ContactParam& p) {
  if (p.kind == ParamKind::choice) return "\"" + std::string(p.choices[0]) + "\" or \"" + std::string(p.choices[1]) + "\"";
  std::ostringstream s;
  if (std::isfinite(p.hi))
    s << (p.lo_open ? "(" : "[") << p.lo << ", " << p.hi << (p.hi_open ? ")" : "]");
  else
    s << (p.lo_open ? "> " : ">= ") << p.lo;
  return s.str();
}

}  // namespace scree
