#include "engine/io/frames.hpp"

#include <sstream>
#include <type_traits>
#include <vector>

#include "engine/contact/registry.hpp"
#include "engine/world.hpp"

namespace scree::io {

namespace {
template <class T>
void frame_field(H5Run& f, int k, const char* name, const std::vector<T>& v, const char* unit) {
  if constexpr (std::is_same_v<T, Vec3>) {
    std::vector<double> flat(3 * v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      for (int c = 0; c < 3; ++c) flat[3 * i + static_cast<std::size_t>(c)] = v[i][c];
    f.frame_field(k, name, flat.data(), v.size(), 3, unit);
  } else if constexpr (std::is_same_v<T, double>) {
    f.frame_field(k, name, v.data(), v.size(), 1, unit);
  } else {
    std::vector<long long> iv(v.begin(), v.end());
    f.frame_field_i64(k, name, iv.data(), iv.size(), unit);
  }
}
}  // namespace

int write_frame(H5Run& f, const World& w) {
  const int k = f.frame_begin(w.time(), w.step_count());
  const Balls& b = w.balls();
#define SCREE_FRAME(name, type, comps, unit, flags, doc) \
  if ((flags)&kFieldFrame) frame_field(f, k, #name, b.name, unit);
  SCREE_BALL_FIELDS(SCREE_FRAME)
#undef SCREE_FRAME
  f.flush();
  return k;
}

void write_tables_meta(H5Run& f, World& w) {
  std::ostringstream m, p;
  const MaterialTable& mt = w.materials();
  for (std::int32_t i = 0; i < mt.size(); ++i) {
    const Material& x = mt[i];
    m << x.name << ": density=" << x.density << " kn=" << x.kn << " ks=" << x.ks << " friction=" << x.friction << " local_damping=" << x.local_damping
      << " young=" << x.young << " poisson=" << x.poisson << "\n";
  }
  for (const ContactSpec& s : mt.contacts()) p << mt[s.a].name << "-" << mt[s.b].name << ": " << contact_spec_text(s) << "\n";
  f.meta_string("materials", m.str());
  f.meta_string("pairs", p.str());
  f.meta_number("dt", w.dt());
}

}  // namespace scree::io
