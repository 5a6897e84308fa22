#include "engine/contact/registry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "engine/contact/model_table.hpp"
#include "engine/core/error.hpp"
#include "engine/io/checkpoint.hpp"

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

namespace {
std::string num_text(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

const ContactParam& param_of(std::string_view key, ParamKind kind) {
  const ContactParam* p = find_contact_param(key);
  if (!p) {
    std::string known;
    for (const ContactParam* c : contact_params()) known += (known.empty() ? "" : ", ") + std::string(c->key);
    throw Error("contact: unknown parameter '" + std::string(key) + "' (accepted: " + known + ")");
  }
  if (p->kind != kind) {
    auto what = [](ParamKind k) { return k == ParamKind::number ? "a number" : k == ParamKind::ratios ? "ratios" : "a name"; };
    throw Error("contact: " + std::string(key) + " takes " + what(p->kind) + " (given " + what(kind) + ")");
  }
  return *p;
}

// the range check of the Lua validator, in its words
void check_range(const ContactParam& p, std::string_view what, double v) {
  if (!std::isfinite(v)) throw Error("contact: " + std::string(what) + " must be finite (got " + num_text(v) + ")");
  const bool below = p.lo_open ? !(v > p.lo) : !(v >= p.lo);
  const bool above = p.hi_open ? !(v < p.hi) : !(v <= p.hi);
  if (!below && !above) return;
  const std::string rule = below ? std::string(p.lo_open ? "> " : ">= ") + num_text(p.lo) : std::string(p.hi_open ? "< " : "<= ") + num_text(p.hi);
  throw Error("contact: " + std::string(what) + " must be " + rule + " (got " + num_text(v) + ")");
}
}  // namespace

void require_model_param(const std::string& model, std::string_view key) {
  const ContactModelInfo& m = kContactModels[static_cast<std::size_t>(contact_model_index(model))];
  std::string list;
  bool takes = false;
  for (const ParamSpec& p : m.params) {
    takes = takes || p.param->key == key;
    list += (list.empty() ? "" : ", ") + std::string(p.param->key);
  }
  if (!takes) throw Error("contact: model '" + model + "' does not take " + std::string(key) + " (it takes: " + list + ")");
}

void apply_contact_param(ContactSpec& s, std::string_view key, double value) {
  const ContactParam* p = find_contact_param(key);
  if (p && p->kind == ParamKind::ratios) {
    apply_contact_param(s, key, RatioPart::normal, value);
    apply_contact_param(s, key, RatioPart::shear, value);
    return;
  }
  const ContactParam& c = param_of(key, ParamKind::number);
  check_range(c, c.key, value);
  if (c.opt)
    s.*c.opt = value;
  else
    s.*c.value = value;
}

void apply_contact_param(ContactSpec& s, std::string_view key, RatioPart part, double value) {
  const ContactParam& c = param_of(key, ParamKind::ratios);
  check_range(c, std::string(c.key) + (part == RatioPart::normal ? " normal" : " shear"), value);
  s.*(part == RatioPart::normal ? c.value : c.value2) = value;
}

void apply_contact_param(ContactSpec& s, std::string_view key, std::string_view value) {
  const ContactParam& c = param_of(key, ParamKind::choice);
  if (value != c.choices[0] && value != c.choices[1])
    throw Error("contact: " + std::string(c.key) + " must be \"" + std::string(c.choices[0]) + "\" or \"" + std::string(c.choices[1]) + "\" (got \"" +
                std::string(value) + "\")");
  s.*c.flag = value == c.choices[1];
}

void check_contact_spec(const ContactSpec& s) {
  const ContactModelInfo& m = kContactModels[static_cast<std::size_t>(contact_model_index(s.model))];
  if (!m.conflict) return;
  const std::string what = m.conflict(s);
  if (!what.empty()) throw Error("contact: " + std::string(what));
}

void resolve_contact_spec(const ContactSpec& s, PairParams& p) {
  p.model = contact_model_index(s.model);
  for (const ContactParam* c : contact_params()) c->resolve(s, p);
}

void save_contact_spec(io::ByteWriter& w, const ContactSpec& s) {
  w.put(s.a);
  w.put(s.b);
  w.put_str(s.model);
  for (const ContactParam* p : contact_params()) {
    if (p->opt) w.put_opt(s.*p->opt);
    if (p->value) w.put(s.*p->value);
    if (p->value2) w.put(s.*p->value2);
    if (p->flag) w.put<std::uint8_t>(s.*p->flag);
  }
}

ContactSpec load_contact_spec(io::ByteReader& r) {
  ContactSpec s;
  s.a = r.get<std::int32_t>();
  s.b = r.get<std::int32_t>();
  s.model = r.get_str();
  for (const ContactParam* p : contact_params()) {
    if (p->opt) s.*p->opt = r.get_opt<double>();
    if (p->value) s.*p->value = r.get<double>();
    if (p->value2) s.*p->value2 = r.get<double>();
    if (p->flag) s.*p->flag = r.get<std::uint8_t>() != 0;
  }
  return s;
}

namespace {
// the shortest %g form that reads back exactly (%.6g, as an ostream writes, when that does)
std::string exact_text(double v) {
  char b[64];
  for (int digits = 6; digits < 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strtod(b, nullptr) == v) return b;
  }
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
}  // namespace

std::string contact_spec_text(const ContactSpec& s) {
  std::string t = "model=" + s.model;
  for (const ContactParam* p : contact_params()) {
    const std::string k(p->key);
    if (p->opt && s.*p->opt) t += " " + k + "=" + exact_text(*(s.*p->opt));
    if (p->value && p->value2)
      t += " " + k + "_normal=" + exact_text(s.*p->value) + " " + k + "_shear=" + exact_text(s.*p->value2);
    else if (p->value)
      t += " " + k + "=" + exact_text(s.*p->value);
    if (p->flag) t += " " + k + "=" + std::string(p->choices[s.*p->flag ? 1 : 0]);
  }
  return t;
}

ContactSpec read_contact_spec_text(std::string_view text) {
  ContactSpec s;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = std::min(text.find(' ', at), text.size());
    const std::string_view item = text.substr(at, end - at);
    at = end + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) throw Error("contact: '" + std::string(item) + "' is not key=value");
    const std::string_view key = item.substr(0, eq);
    const std::string value(item.substr(eq + 1));
    if (key == "model") {
      s.model = value;
      continue;
    }
    bool known = false;
    for (const ContactParam* p : contact_params()) {
      const std::string k(p->key);
      if (p->kind == ParamKind::choice && key == k) {
        apply_contact_param(s, k, std::string_view(value));
      } else if (p->kind == ParamKind::ratios && (key == k + "_normal" || key == k + "_shear")) {
        apply_contact_param(s, k, key == k + "_normal" ? RatioPart::normal : RatioPart::shear, std::strtod(value.c_str(), nullptr));
      } else if (p->kind == ParamKind::number && key == k) {
        apply_contact_param(s, k, std::strtod(value.c_str(), nullptr));
      } else {
        continue;
      }
      known = true;
    }
    if (!known) throw Error("contact: unknown parameter '" + std::string(key) + "' in '" + std::string(text) + "'");
  }
  return s;
}

namespace {
const ContactModelInfo& row_of(const PairParams& p) { return kContactModels[static_cast<std::size_t>(p.model)]; }
}  // namespace

double normal_stiffening(const PairParams& p) {
  const ContactModelInfo& m = row_of(p);
  return m.stiffening ? m.stiffening(p) : 1.0;
}

void check_model_inputs(const PairParams& p, const Material& a, const Material& b) {
  const ContactModelInfo& m = row_of(p);
  const std::string uses = "contact " + a.name + "-" + b.name + " uses model '" + std::string(m.name) + "', which needs ";
  for (const Material* c : {&a, &b})
    for (const MaterialInput& in : m.reads)
      if (in.ok && !in.ok(*c)) throw Error(uses + std::string(in.need) + " of material '" + c->name + "'");
  if (m.needs_stiffness && (!(p.kn > 0) || !(p.ks > 0)))
    throw Error(uses + "kn and ks (give material '" + (a.kn > 0 ? b.name : a.name) + "' kn, or assign another model with w:contact)");
}

std::uint32_t ball_rule(const PairParams& p) { return row_of(p).ball_step ? std::uint32_t{1} << p.model : 0; }

double ball_rule_step(std::uint32_t rules, const Material& m, double radius) {
  double t = kInf;
  for (std::size_t i = 0; i < kContactModelCount; ++i)
    if ((rules >> i) & 1u) t = std::min(t, kContactModels[i].ball_step(m, radius));
  return t;
}

bool model_needs_aux(std::string_view model) {
  for (const ContactModelInfo& m : kContactModels)
    if (m.name == model) return m.needs_aux;
  return false;
}

}  // namespace scree
