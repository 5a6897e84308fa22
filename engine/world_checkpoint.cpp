// Checkpoints: the World's complete state as a byte stream (engine/io/checkpoint.hpp holds the
// file container). Everything a step reads is saved — including the neighbour list, its split
// and the contact histories — so that a restored world continues bit for bit; scratch buffers
// that a step rewrites before reading are not.
#include <sstream>

#include "engine/contact/registry.hpp"
#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/io/checkpoint.hpp"
#include "engine/world.hpp"

namespace scree {

namespace {

static_assert(io::kBlittable<WorldOptions>);

constexpr std::uint64_t kMagic = 0x5343524545434b31ull;  // "SCREECK1"

}  // namespace

void World::checkpoint(const std::string& path, const io::SceneTags& scene) const {
  std::vector<unsigned char> state;
  save_state(state);
  io::write_checkpoint(path, state, static_cast<long long>(step_), time_, scene);
  log_line(LogLevel::info, strf("checkpoint '%s': step %lld, t = %.6g s, %zu balls, %zu bytes", path.c_str(), static_cast<long long>(step_), time_,
                                balls_.size(), state.size()));
}

std::unique_ptr<World> World::restore(const std::string& path, const io::SceneTags* expect) {
  if (expect) {
    const std::string diff = io::scene_differences(io::read_checkpoint_scene(path), *expect);
    if (!diff.empty()) throw Error("checkpoint '" + path + "' was saved from a different scene: " + diff);
  }
  const std::vector<unsigned char> state = io::read_checkpoint(path);
  io::ByteReader r(state, "checkpoint '" + path + "'");
  if (r.get<std::uint64_t>() != kMagic) throw Error("checkpoint '" + path + "': the state does not start like a Scree world");
  const auto opt = r.get<WorldOptions>();
  auto w = std::make_unique<World>(opt);
  w->load_state(state, "checkpoint '" + path + "'");
  return w;
}

void World::save_state(std::vector<unsigned char>& out) const {
  io::ByteWriter w;
  w.put(kMagic);
  w.put(opt_);
  // materials (index 0 is the built-in rigid one) and the pair table, replayed on restore
  w.put<std::int32_t>(mats_.size());
  for (std::int32_t i = 1; i < mats_.size(); ++i) {
    const Material& m = mats_[i];
    w.put_str(m.name);
    for (double v : {m.density, m.kn, m.ks, m.friction, m.local_damping, m.young, m.poisson}) w.put(v);
    w.put<std::uint8_t>(m.rigid);
  }
  w.put<std::uint64_t>(mats_.contacts().size());
  for (const ContactSpec& c : mats_.contacts()) save_contact_spec(w, c);
  // the systems, each its own save
  balls_.save(w);
  pc_.save(w);
  pw_.save(w);
  w.put_vec(fdamp_);
  w.put_vec(tdamp_);
  w.put<std::uint8_t>(any_local_damping_);
  cl_.save(w);
  bo_.save(w);
  mc_.save(w);
  bd_.save(w);
  ledger_.save(w);
  // the step's own state
  w.put<std::uint8_t>(need_aux_);
  for (double v : {skin_, dt_, time_, max_rel_overlap_, max_disp2_}) w.put(v);
  for (bool b : {list_valid_, forces_valid_, dt_dirty_}) w.put<std::uint8_t>(b);
  for (std::int64_t v : {step_, builds_, next_wall_id_}) w.put(v);
  w.put<std::uint64_t>(first_bad_);
  std::ostringstream rng;
  rng << rng_;
  w.put_str(rng.str());
  w.put(kMagic);
  out = w.bytes();
}

void World::load_state(const std::vector<unsigned char>& in, const std::string& what) {
  io::ByteReader r(in, what);
  r.get<std::uint64_t>();
  opt_ = r.get<WorldOptions>();
  const auto nm = r.get<std::int32_t>();
  for (std::int32_t i = 1; i < nm; ++i) {
    Material m;
    m.name = r.get_str();
    for (double* v : {&m.density, &m.kn, &m.ks, &m.friction, &m.local_damping, &m.young, &m.poisson}) *v = r.get<double>();
    m.rigid = r.get<std::uint8_t>() != 0;
    mats_.add(m);
  }
  const auto nc = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < nc; ++k) mats_.set_contact(load_contact_spec(r));
  mats_.resolve();
  balls_.load(r);
  pc_.load(r);
  pw_.load(r);
  r.get_vec(fdamp_);
  r.get_vec(tdamp_);
  any_local_damping_ = r.get<std::uint8_t>() != 0;
  cl_.load(r);
  bo_.load(r, what);
  mc_.load(r);
  bd_.load_state(r);
  ledger_.load(r);
  need_aux_ = r.get<std::uint8_t>() != 0;
  for (double* v : {&skin_, &dt_, &time_, &max_rel_overlap_, &max_disp2_}) *v = r.get<double>();
  for (bool* b : {&list_valid_, &forces_valid_, &dt_dirty_}) *b = r.get<std::uint8_t>() != 0;
  for (std::int64_t* v : {&step_, &builds_, &next_wall_id_}) *v = r.get<std::int64_t>();
  first_bad_ = r.get<std::uint64_t>();
  std::istringstream rng(r.get_str());
  rng >> rng_;
  if (r.get<std::uint64_t>() != kMagic || !r.done()) throw Error(what + ": the state does not end where it should (an incompatible checkpoint)");
}

std::uint64_t World::state_hash() const {
  // FNV-1a over the checkpoint's bytes: the hash covers exactly what a checkpoint saves
  std::vector<unsigned char> bytes;
  save_state(bytes);
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace scree
