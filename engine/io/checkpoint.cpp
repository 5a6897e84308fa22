#include "engine/io/checkpoint.hpp"

#include <hdf5.h>

#include <cerrno>
#include <cstdio>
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
  std::string s(H5Tget_size(t.id), '\0');
  H mt{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mt.id, s.size());
  if (H5Aread(a.id, mt.id, s.data()) < 0) return "";
  return std::string(s.c_str());
}

}  // namespace

void write_checkpoint(const std::string& path, const std::vector<unsigned char>& state, long long step, double time) {
  const std::string tmp = path + ".tmp";
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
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

std::vector<unsigned char> read_checkpoint(const std::string& path) {
  const std::string what = "checkpoint '" + path + "'";
  if (!std::filesystem::exists(path)) throw Error(what + ": no such file");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Error(what + ": not a readable HDF5 file (truncated or not a checkpoint)");
  H f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw Error(what + ": cannot open (truncated or not a checkpoint)");
  if (H5Lexists(f.id, "checkpoint", H5P_DEFAULT) <= 0) throw Error(what + ": an HDF5 file, but not a Scree checkpoint (no /checkpoint)");
  H g{H5Gopen2(f.id, "checkpoint", H5P_DEFAULT), H5Gclose};
  if (read_str(g.id, "format") != "scree-checkpoint") throw Error(what + ": not a Scree checkpoint (format attribute)");
  long long version = -1;
  read_i64(g.id, "version", version);
  if (version != kCheckpointVersion)
    throw Error(strf("%s: written by Scree %s in checkpoint format %lld; this Scree (%s) reads format %lld only", what.c_str(),
                     read_str(g.id, "scree_version").c_str(), version, SCREE_VERSION, static_cast<long long>(kCheckpointVersion)));
  unsigned long long bytes = 0, sum = 0;
  if (!read_u64(g.id, "bytes", bytes) || !read_u64(g.id, "checksum", sum)) throw Error(what + ": its size or checksum attribute is missing");
  H d{H5Dopen2(g.id, "state", H5P_DEFAULT), H5Dclose};
  if (d.id < 0) throw Error(what + ": no state dataset");
  H sp{H5Dget_space(d.id), H5Sclose};
  hsize_t n = 0;
  H5Sget_simple_extent_dims(sp.id, &n, nullptr);
  if (n != bytes) throw Error(strf("%s: the state holds %llu bytes, its header says %llu (truncated)", what.c_str(), static_cast<unsigned long long>(n), bytes));
  std::vector<unsigned char> state(n);
  if (H5Dread(d.id, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, state.data()) < 0) throw Error(what + ": cannot read the state (truncated)");
  if (fnv1a(state) != sum) throw Error(what + ": the checksum does not match (the file is damaged)");
  return state;
}

}  // namespace scree::io
