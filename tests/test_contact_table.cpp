// The contact-model table drives everything model-specific: every model's parameters are in the
// registry rows, in `scree help models`, in w:contact's options, and come back unchanged through
// w:contact and the HDF5 pairs metadata and through a checkpoint; the checkpoint's byte layout of
// a pair entry is pinned.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/contact/model_table.hpp"
#include "engine/contact/models.hpp"
#include "engine/core/error.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/io/h5file.hpp"
#include "helpers.hpp"
#include "host.hpp"
#include "lua/schema.hpp"

using namespace scree;

namespace {

// a value in the parameter's range with many digits, different per `salt`
double sample(const ContactParam& p, int salt) {
  const double f = 0.1234567891234567 + 0.0731 * salt;
  return std::isfinite(p.hi) ? p.lo + (p.hi - p.lo) * f : p.lo + 1e5 * f;
}

// every field of two specs agrees (materials, model and each parameter's field)
bool same(const ContactSpec& x, const ContactSpec& y) {
  if (x.a != y.a || x.b != y.b || x.model != y.model) return false;
  for (const ContactParam* p : contact_params()) {
    if (p->opt && x.*p->opt != y.*p->opt) return false;
    if (p->value && x.*p->value != y.*p->value) return false;
    if (p->value2 && x.*p->value2 != y.*p->value2) return false;
    if (p->flag && x.*p->flag != y.*p->flag) return false;
  }
  return true;
}

// a spec of `model` with every parameter it takes set away from its default; of parameters that
// exclude each other the first one listed is kept for an even salt, the last for an odd one
ContactSpec full_spec(const ContactModelInfo& m, int salt) {
  ContactSpec s;
  s.model = std::string(m.name);
  for (std::size_t i = 0; i < m.params.size(); ++i) {
    const ContactParam& p = *m.params[salt % 2 ? m.params.size() - 1 - i : i].param;
    ContactSpec t = s;
    if (p.kind == ParamKind::number) apply_contact_param(t, p.key, sample(p, salt));
    if (p.kind == ParamKind::ratios) {
      apply_contact_param(t, p.key, RatioPart::normal, sample(p, salt));
      apply_contact_param(t, p.key, RatioPart::shear, sample(p, salt + 1));
    }
    if (p.kind == ParamKind::choice) apply_contact_param(t, p.key, p.choices[1]);
    if (!m.conflict || m.conflict(t).empty()) s = t;
  }
  return s;
}

// the same spec as a w:contact call between material `mat` and itself
std::string lua_call(const ContactModelInfo& m, const ContactSpec& s, const std::string& mat) {
  std::string t = "w:contact{ between = { '" + mat + "', '" + mat + "' }, model = '" + std::string(m.name) + "'";
  char b[64];
  auto num = [&](double v) {
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };
  for (const ParamSpec& u : m.params) {
    const ContactParam& p = *u.param;
    const std::string k(p.key);
    if (p.opt && s.*p.opt) t += ", " + k + " = " + num(*(s.*p.opt));
    if (p.kind == ParamKind::number && p.value) t += ", " + k + " = " + num(s.*p.value);
    if (p.kind == ParamKind::ratios) t += ", " + k + " = { viscous = { normal = " + num(s.*p.value) + ", shear = " + num(s.*p.value2) + " } }";
    if (p.kind == ParamKind::choice) t += ", " + k + " = '" + std::string(p.choices[s.*p.flag ? 1 : 0]) + "'";
  }
  return t + " }\n";
}

}  // namespace

TEST_CASE("the contact-model table: every parameter is in the rows, the help and w:contact's options", "[core]") {
  REQUIRE(contact_models().size() == kContactModelCount);
  REQUIRE(contact_models()[0].name == kDefaultContactModel);
  const std::string help = lua::help_text("models");
  const lua::CallSpec* call = lua::find_call("contact");
  REQUIRE(call != nullptr);
  for (std::size_t i = 0; i < contact_models().size(); ++i) {
    const ContactModelInfo& m = contact_models()[i];
    CAPTURE(m.name);
    REQUIRE(contact_model_index(std::string(m.name)) == static_cast<std::int32_t>(i));
    REQUIRE(m.force != nullptr);
    REQUIRE(!m.params.empty());
    REQUIRE(!m.reads.empty());
    REQUIRE(help.find("model " + std::string(m.name) + "\n") != std::string::npos);
    std::string reads;
    for (const MaterialInput& r : m.reads) reads += (reads.empty() ? "" : ", ") + std::string(r.name);
    REQUIRE(help.find("reads the materials' " + reads + "\n") != std::string::npos);
    for (const ParamSpec& u : m.params) {
      const std::string k(u.param->key);
      CAPTURE(k);
      REQUIRE(find_contact_param(k) == u.param);
      REQUIRE(help.find("\n  " + k + " ") != std::string::npos);
      REQUIRE(help.find(std::string(u.doc) + " (default: " + std::string(u.deflt) + ")") != std::string::npos);
      bool option = false;
      for (const lua::OptSpec& o : call->opts) option = option || o.key == k;
      REQUIRE(option);
      REQUIRE_NOTHROW(require_model_param(std::string(m.name), k));
    }
  }
  // every listed parameter is taken by some model, and w:contact takes exactly those besides the pair and the model
  for (const ContactParam* p : contact_params()) {
    bool taken = false;
    for (const ContactModelInfo& m : contact_models())
      for (const ParamSpec& u : m.params) taken = taken || u.param == p;
    CHECK(taken);
  }
  REQUIRE(call->opts.size() == contact_params().size() + 2);
  REQUIRE_THROWS_WITH(require_model_param("hertz_mindlin", "gamma"),
                      "contact: model 'hertz_mindlin' does not take gamma (it takes: restitution, friction, termination, rolling)");
}

TEST_CASE("the contact-model table: the per-model rules", "[core]") {
  for (const ContactModelInfo& m : contact_models()) {
    CAPTURE(m.name);
    REQUIRE(model_needs_aux(m.name) == m.needs_aux);
    PairParams p;
    p.model = contact_model_index(std::string(m.name));
    p.wb_ratio = 4;
    REQUIRE(normal_stiffening(p) == (m.stiffening ? m.stiffening(p) : 1.0));
    REQUIRE((ball_rule(p) != 0) == (m.ball_step != nullptr));
  }
  REQUIRE_FALSE(model_needs_aux("no_such_model"));
  // the dispatch reaches each row's force function
  ContactFrame f{Vec3::UnitZ(), 1e-5, -0.1, Vec3(0.01, 0, 0), 0.005, 0.001, 1e-6};
  for (std::size_t i = 0; i < contact_models().size(); ++i) {
    PairParams p;
    p.model = static_cast<std::int32_t>(i);
    p.kn = 1e5;
    p.ks = 8e4;
    p.mu = 0.5;
    p.e_star = 1e8;
    p.g_star = 4e7;
    ContactHistory h1, h2;
    ContactAux a1, a2;
    const ContactResult r1 = contact_force(f, p, h1, &a1);
    const ContactResult r2 = contact_models()[i].force(f, p, h2, &a2);
    REQUIRE(r1.force == r2.force);
    REQUIRE(r1.strain == r2.strain);
  }
}

TEST_CASE("w:contact parameters: the engine's parsing and the text form read back exactly", "[core]") {
  for (const ContactModelInfo& m : contact_models()) {
    CAPTURE(m.name);
    for (int salt = 0; salt < 3; ++salt) {
      const ContactSpec s = full_spec(m, salt);
      const std::string text = contact_spec_text(s);
      CAPTURE(text);
      for (const ParamSpec& u : m.params)
        if (!u.param->opt || s.*u.param->opt) REQUIRE(text.find(" " + std::string(u.param->key)) != std::string::npos);
      REQUIRE(same(read_contact_spec_text(text), s));
    }
  }
  ContactSpec s;
  REQUIRE_THROWS_WITH(apply_contact_param(s, "restitution", 0.0), "contact: restitution must be > 0 (got 0)");
  REQUIRE_THROWS_WITH(apply_contact_param(s, "termination", std::string_view("zero")),
                      "contact: termination must be \"overlap\" or \"force\" (got \"zero\")");
  REQUIRE_THROWS_WITH(apply_contact_param(s, "damping", RatioPart::shear, 1.5), "contact: damping shear must be <= 1 (got 1.5)");
  REQUIRE_THROWS_AS(apply_contact_param(s, "stiffness", 1.0), Error);
  REQUIRE_THROWS_WITH(apply_contact_param(s, "termination", 1.0), "contact: termination takes a name (given a number)");
  s.model = "walton_braun";
  s.restitution = 0.5;
  s.unload_growth = 10;
  REQUIRE_THROWS_WITH(check_contact_spec(s), "contact: give restitution (mode 1) or unload_growth (mode 2), not both");
}

TEST_CASE("every model's parameters come back through w:contact and the HDF5 pairs metadata", "[io]") {
  std::string script = "local w = scree.world{}\n";
  std::vector<ContactSpec> want;
  for (std::size_t i = 0; i < 2 * contact_models().size(); ++i) {
    const ContactModelInfo& m = contact_models()[i / 2];
    const std::string mat = "m" + std::to_string(want.size() + 1);
    script += "w:material{ name = '" + mat + "', density = 2000, kn = 1e5, young = 1e8, poisson = 0.3 }\n";
    ContactSpec s = full_spec(m, static_cast<int>(want.size()));
    s.a = s.b = static_cast<std::int32_t>(want.size() + 1);
    script += lua_call(m, s, mat);
    want.push_back(s);
  }
  script += "w:run{ steps = 1 }\n";
  const test::CmdResult r = test::run_script_in("contact_table", script);
  INFO(script << r.out);
  REQUIRE(r.code == 0);
  const std::string pairs = io::read_meta_string((test::temp_dir("contact_table") / "out" / "script.h5").string(), "pairs");
  INFO(pairs);
  std::size_t at = 0;
  for (const ContactSpec& s : want) {
    const std::size_t end = pairs.find('\n', at);
    REQUIRE(end != std::string::npos);
    const std::string line = pairs.substr(at, end - at);
    at = end + 1;
    const std::string name = "m" + std::to_string(s.a);
    REQUIRE(line.rfind(name + "-" + name + ": ", 0) == 0);
    ContactSpec got = read_contact_spec_text(line.substr(name.size() * 2 + 3));
    got.a = got.b = s.a;
    REQUIRE(same(got, s));
  }
}

TEST_CASE("every model's parameters come back through a checkpoint, in the pinned byte layout", "[io]") {
  // the layout of one pair-table entry (a change needs a new io::kCheckpointVersion)
  ContactSpec s;
  s.a = 1;
  s.b = 2;
  s.model = "walton_braun";
  s.kn = 1.5e5;
  s.friction = 0.3;
  s.damping_normal = 0.2;
  s.damping_shear = 0.1;
  s.restitution = 0.8;
  s.rolling = 0.05;
  s.gamma = 0.5;
  s.end_at_zero_force = true;
  io::ByteWriter pinned;
  pinned.put(s.a);
  pinned.put(s.b);
  pinned.put_str(s.model);
  pinned.put_opt(s.kn);
  pinned.put_opt(s.ks);
  pinned.put_opt(s.friction);
  pinned.put(s.damping_normal);
  pinned.put(s.damping_shear);
  pinned.put_opt(s.restitution);
  pinned.put(s.rolling);
  pinned.put_opt(s.unload_growth);
  pinned.put_opt(s.gamma);
  pinned.put<std::uint8_t>(s.end_at_zero_force);
  io::ByteWriter w;
  save_contact_spec(w, s);
  REQUIRE(w.bytes() == pinned.bytes());
  io::ByteReader r(w.bytes(), "test");
  REQUIRE(same(load_contact_spec(r), s));
  REQUIRE(r.done());
  // a world with one entry per model, through a checkpoint file
  test::TempDir tmp("contact_table_ckpt");
  World world(WorldOptions{});
  std::vector<ContactSpec> want;
  for (std::size_t i = 0; i < 2 * contact_models().size(); ++i) {
    const ContactModelInfo& m = contact_models()[i / 2];
    Material mat = test::make_material("", 2000, 1e5, 1e5, 0.5);
    mat.name = "m" + std::to_string(want.size() + 1);
    ContactSpec c = full_spec(m, static_cast<int>(want.size()));
    c.a = c.b = world.add_material(mat);
    world.set_contact(c);
    want.push_back(c);
  }
  world.checkpoint(tmp.file("c.h5"));
  const auto back = World::restore(tmp.file("c.h5"));
  const auto& got = back->materials().contacts();
  REQUIRE(got.size() == want.size());
  for (std::size_t i = 0; i < want.size(); ++i) REQUIRE(same(got[i], want[i]));
}
