#include "engine/io/checkpoint.hpp"

#include <hdf5.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "engine/core/log.hpp"

namespace scree::io {

namespace {

std::uint64_t fnv1a(const std::vector<unsigned char>& b) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : b) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// closes an HDF5 handle on scope exit
struct H {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H() {
    if (id >= 0) close(id);
  }
};

void attr_i64(hid_t obj, const char* name, long long v) {
  H sp{H5Screate(H5S_SCALAR), H5Sclose};
  H a{H5Acreate2(obj, name, H5T_NATIVE_LLONG, sp.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_LLONG, &v) < 0) throw Error(std::string("cannot write attribute ") + name);
}
void attr_u64(hid_t obj, const char* name, unsigned long long v) {
  H sp{H5Screate(H5S_SCALAR), H5Sclose};
  H a{H5Acreate2(obj, name, H5T_NATIVE_ULLONG, sp.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_ULLONG, &v) < 0) throw Error(std::string("cannot write attribute ") + name);
}
void attr_f64(hid_t obj, const char* name, double v) {
  H sp{H5Screate(H5S_SCALAR), H5Sclose};
  H a{H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, sp.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_DOUBLE, &v) < 0) throw Error(std::string("cannot write attribute ") + name);
}
void attr_str(hid_t obj, const char* name, const std::string& v) {
  H t{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(t.id, v.size() + 1);
  H sp{H5Screate(H5S_SCALAR), H5Sclose};
  H a{H5Acreate2(obj, name, t.id, sp.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (a.id < 0 || H5Awrite(a.id, t.id, v.c_str()) < 0) throw Error(std::string("cannot write attribute ") + name);
}
bool read_i64(hid_t obj, const char* name, long long& v) {
  if (H5Aexists(obj, name) <= 0) return false;
  H a{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  return a.id >= 0 && H5Aread(a.id, H5T_NATIVE_LLONG, &v) >= 0;
}
bool read_u64(hid_t obj, const char* name, unsigned long long& v) {
  if (H5Aexists(obj, name) <= 0) return false;
  H a{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  return a.id >= 0 && H5Aread(a.id, H5T_NATIVE_ULLONG, &v) >= 0;
}
std::string read_str(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return "";
  H a{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  H t{H5Aget_type(a.id), H5Tclose};
  if (H5Tget_class(t.id) != H5T_STRING) return "";
  // one byte more than the stored size: a fixed-length string that fills its size (written
  // null-padded, as h5py does) keeps its last character when read null-terminated
  std::string s(H5Tget_size(t.id) + 1, '\0');
  H mt{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mt.id, s.size());
  if (H5Aread(a.id, mt.id, s.data()) < 0) return "";
  return std::string(s.c_str());
}

}  // namespace

namespace {

std::string encode_scene(const SceneTags& scene) {
  std::string s;
  for (const auto& [k, v] : scene) {
    if (k.find_first_of("\t\n") != std::string::npos || v.find_first_of("\t\n") != std::string::npos)
      throw Error("scene tag '" + k + "': keys and values may not hold tabs or line breaks");
    s += k + "\t" + v + "\n";
  }
  return s;
}

SceneTags decode_scene(const std::string& s) {
  SceneTags out;
  std::size_t at = 0;
  while (at < s.size()) {
    const std::size_t nl = s.find('\n', at), tab = s.find('\t', at);
    if (nl == std::string::npos || tab == std::string::npos || tab > nl) break;
    out.emplace_back(s.substr(at, tab - at), s.substr(tab + 1, nl - tab - 1));
    at = nl + 1;
  }
  return out;
}

}  // namespace

std::string scene_differences(const SceneTags& file, const SceneTags& expected) {
  auto find = [](const SceneTags& t, const std::string& k) -> const std::string* {
    for (const auto& kv : t)
      if (kv.first == k) return &kv.second;
    return nullptr;
  };
  std::string out;
  auto add = [&](const std::string& k, const std::string* a, const std::string* b) {
    out += (out.empty() ? "" : "; ") + k + " = " + (a ? *a : "(none)") + " in the file, " + (b ? *b : "(none)") + " here";
  };
  for (const auto& [k, v] : expected) {
    const std::string* f = find(file, k);
    if (!f || *f != v) add(k, f, &v);
  }
  for (const auto& [k, v] : file)
    if (!find(expected, k)) add(k, &v, nullptr);
  return out;
}

void LoadCheck::fail(const std::string& field, const std::string& value, const std::string& rule) const {
  throw Error(what_ + ": " + field + " = " + value + " is out of range: " + rule + " (the file is damaged or was not written by Scree)");
}

void LoadCheck::refuse(const std::string& field, const std::string& text) const {
  throw Error(what_ + ": " + field + "." + text + " (the file is damaged or was not written by Scree)");
}

void LoadCheck::index(const std::string& field, long long v, long long lo, long long hi) const {
  if (v >= lo && v < hi) return;
  fail(field, std::to_string(v),
       hi > lo ? strf("it must be from %lld to %lld", lo, hi - 1) : strf("there is nothing for it to refer to (%lld entries)", hi < 0 ? 0 : hi));
}

void LoadCheck::count(const std::string& field, std::size_t got, std::size_t want) const {
  if (got != want) fail(field + " entries", std::to_string(got), strf("there must be %zu", want));
}

void LoadCheck::flag(const std::string& field, const void* byte) const {
  unsigned char b = 0;
  std::memcpy(&b, byte, 1);
  if (b > 1) fail(field, std::to_string(b), "a flag is 0 or 1");
}

void LoadCheck::finite(const std::string& field, double v, double lo) const {
  if (std::isfinite(v) && v >= lo) return;
  fail(field, strf("%g", v), lo > -kHuge ? strf("it must be finite and >= %g", lo) : std::string("it must be finite"));
}

void LoadCheck::not_finite(const std::string& field, double x, double y, double z) const {
  fail(field, strf("(%g, %g, %g)", x, y, z), "every component must be finite");
}

std::size_t LoadCheck::rows(const std::string& field, const std::vector<std::int32_t>& start, std::size_t entries) const {
  if (start.empty()) {
    if (entries != 0) fail(field + " entries", "0", strf("its rows must cover the %zu entries", entries));
    return 0;
  }
  if (start[0] != 0) fail(field + "[0]", std::to_string(start[0]), "the first row starts at 0");
  for (std::size_t i = 1; i < start.size(); ++i)
    if (start[i] < start[i - 1])
      fail(strf("%s[%zu]", field.c_str(), i), std::to_string(start[i]), strf("a row cannot start before the one above (%d)", start[i - 1]));
  if (static_cast<std::size_t>(start.back()) != entries)
    fail(strf("%s[%zu]", field.c_str(), start.size() - 1), std::to_string(start.back()), strf("the last row must end at the %zu entries", entries));
  return start.size() - 1;
}

namespace {

// What an existing file is, for a checkpoint about to be written over it: "" for a Scree
// checkpoint (which may be replaced), else what it is, for the refusal.
std::string not_a_checkpoint(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "it is a directory or another thing that is not a file";
  if (H5Fis_hdf5(path.c_str()) <= 0) return "it is not an HDF5 file";
  H f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) return "it is an HDF5 file that cannot be opened (a run file still being written?)";
  if (H5Lexists(f.id, "checkpoint", H5P_DEFAULT) > 0) {
    H g{H5Gopen2(f.id, "checkpoint", H5P_DEFAULT), H5Gclose};
    if (g.id >= 0 && read_str(g.id, "format") == "scree-checkpoint") return "";
  }
  if (H5Lexists(f.id, "frames", H5P_DEFAULT) > 0 && H5Lexists(f.id, "series", H5P_DEFAULT) > 0)
    return "it is a Scree run file (series and frames), not a checkpoint";
  return "it is an HDF5 file without a Scree checkpoint in it";
}

// A temporary file left by a checkpoint that was killed while writing: empty or HDF5. Removed
// (and said so); anything else of that name is someone else's file and stops the write.
void clear_stray_tmp(const std::string& path, const std::string& tmp) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(tmp, ec)) return;
  const bool ours = fs::is_regular_file(tmp, ec) && (fs::file_size(tmp, ec) == 0 || H5Fis_hdf5(tmp.c_str()) > 0);
  if (!ours)
    throw Error("checkpoint '" + path + "': '" + tmp +
                "' is in the way and is not a checkpoint's temporary file (not empty, not HDF5): remove it or choose another name");
  if (!fs::remove(tmp, ec) || ec)
    throw Error("checkpoint '" + path + "': cannot remove the stray '" + tmp + "' of an earlier checkpoint: " + ec.message());
  log_line(LogLevel::warn, "checkpoint '" + path + "': removed '" + tmp + "', left by a checkpoint that did not finish (a killed run)");
}

}  // namespace

void write_checkpoint(const std::string& path, const std::vector<unsigned char>& state, long long step, double time, const SceneTags& scene) {
  const std::string tmp = path + ".tmp";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // never over a file that is not a checkpoint: a run file, a script, someone's data
  {
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) {
      const std::string why = not_a_checkpoint(path);
      if (!why.empty())
        throw Error("checkpoint '" + path + "': a file of that name exists and " + why +
                    ", so it is not overwritten: choose another name or remove it");
    }
  }
  clear_stray_tmp(path, tmp);
  try {
    H f{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (f.id < 0) throw Error("cannot create the file (does its folder exist and is it writable?)");
    H g{H5Gcreate2(f.id, "checkpoint", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    const hsize_t n = state.size();
    H sp{H5Screate_simple(1, &n, nullptr), H5Sclose};
    H d{H5Dcreate2(g.id, "state", H5T_NATIVE_UCHAR, sp.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
    if (d.id < 0 || H5Dwrite(d.id, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, state.data()) < 0) throw Error("cannot write the state");
    attr_str(g.id, "format", "scree-checkpoint");
    attr_i64(g.id, "version", kCheckpointVersion);
    attr_str(g.id, "scree_version", SCREE_VERSION);
    attr_i64(g.id, "step", step);
    attr_f64(g.id, "time", time);
    attr_u64(g.id, "bytes", state.size());
    attr_u64(g.id, "checksum", fnv1a(state));
    if (!scene.empty()) attr_str(g.id, "scene", encode_scene(scene));
    if (H5Fflush(f.id, H5F_SCOPE_GLOBAL) < 0) throw Error("cannot flush the file");
  } catch (const Error& e) {
    std::remove(tmp.c_str());
    throw Error("checkpoint '" + path + "': " + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error("checkpoint '" + path + "': cannot rename the finished file into place: " + ec.message());
  }
}

namespace {

// opens path's /checkpoint group and hands it to fn; errors name the file
template <class Fn>
auto with_checkpoint_group(const std::string& path, Fn fn) {
  const std::string what = "checkpoint '" + path + "'";
  if (!std::filesystem::exists(path)) throw Error(what + ": no such file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Error(what + ": not a readable HDF5 file (truncated or not a checkpoint)");
  H f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw Error(what + ": cannot open (truncated or not a checkpoint)");
  if (H5Lexists(f.id, "checkpoint", H5P_DEFAULT) <= 0) {
    if (H5Lexists(f.id, "frames", H5P_DEFAULT) > 0 && H5Lexists(f.id, "series", H5P_DEFAULT) > 0)
      throw Error(what + ": a Scree run file (series and frames), not a checkpoint: restore a file written by w:checkpoint");
    throw Error(what + ": an HDF5 file, but not a Scree checkpoint (no /checkpoint)");
  }
  H g{H5Gopen2(f.id, "checkpoint", H5P_DEFAULT), H5Gclose};
  return fn(g.id, what);
}

}  // namespace

SceneTags read_checkpoint_scene(const std::string& path) {
  return with_checkpoint_group(path, [](hid_t g, const std::string&) { return decode_scene(read_str(g, "scene")); });
}

std::vector<unsigned char> read_checkpoint(const std::string& path) {
  return with_checkpoint_group(path, [](hid_t g, const std::string& what) {
    if (read_str(g, "format") != "scree-checkpoint") throw Error(what + ": not a Scree checkpoint (format attribute)");
    long long version = -1;
    read_i64(g, "version", version);
    if (version != kCheckpointVersion)
      throw Error(strf("%s: written by Scree %s in checkpoint format %lld; this Scree (%s) reads format %lld only", what.c_str(),
                       read_str(g, "scree_version").c_str(), version, SCREE_VERSION, static_cast<long long>(kCheckpointVersion)));
    unsigned long long bytes = 0, sum = 0;
    if (!read_u64(g, "bytes", bytes) || !read_u64(g, "checksum", sum)) throw Error(what + ": its size or checksum attribute is missing");
    H d{H5Dopen2(g, "state", H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw Error(what + ": no state dataset");
    H sp{H5Dget_space(d.id), H5Sclose};
    hsize_t n = 0;
    // the rank first: H5Sget_simple_extent_dims writes one extent per dimension
    if (H5Sget_simple_extent_ndims(sp.id) != 1) throw Error(what + ": the state is not a one-dimensional byte array (a damaged file)");
    H5Sget_simple_extent_dims(sp.id, &n, nullptr);
    if (n != bytes)
      throw Error(strf("%s: the state holds %llu bytes, its header says %llu (truncated)", what.c_str(), static_cast<unsigned long long>(n), bytes));
    std::vector<unsigned char> state(n);
    if (H5Dread(d.id, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, state.data()) < 0) throw Error(what + ": cannot read the state (truncated)");
    if (fnv1a(state) != sum) throw Error(what + ": the checksum does not match (the file is damaged)");
    return state;
  });
}

}  // namespace scree::io
