// H5Run: the run's HDF5 file, written so that a run killed at any moment leaves a readable
// file (docs/hdf5.md, "Flushing, and what survives a crash").
//
// HDF5 without SWMR writes its metadata in no particular order during a flush, so a kill
// inside a flush can leave a link or index pointing at a block not yet written. Two rules
// shrink that window to rare events (listed in the doc):
//  1. The library is touched only in short bursts, each ending in H5Fflush(GLOBAL); between
//     bursts HDF5 writes nothing, so the file on disk is whole.
//  2. Within a burst, what readers can already reach changes only in place: new objects are
//     made anonymous, completed and flushed first, then linked in a burst of their own; series
//     chunks are allocated one flush before the extent grows into them; group headers are
//     sized up front so adding a link does not need a new header block.
#include "engine/io/h5file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"
#include "engine/core/log.hpp"
#include "engine/io/xdmf.hpp"

namespace scree::io {
namespace {

constexpr hsize_t kChunkRows = 1024;                 // 8 KiB chunks: small rewrite per flush
constexpr std::size_t kMaxPendingValues = 1u << 22;  // 32 MiB of buffered rows forces a flush
constexpr double kXdmfSeconds = 2.0;                 // the sidecar is rewritten at most this often (and at close)

// Owns one HDF5 identifier so that every error path closes what it opened.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Hid() { reset(); }
  Hid(Hid&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = H5I_INVALID_HID; }
  Hid& operator=(Hid&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Keeps the innermost (most specific) message of the HDF5 error stack.
herr_t keep_innermost(unsigned n, const H5E_error2_t* err, void* data) {
  if (n == 0 && err != nullptr && err->desc != nullptr) *static_cast<std::string*>(data) = err->desc;
  return 0;
}

// Why the last HDF5 call failed, in words; clears the error stack. HDF5 puts the OS error
// inside "error message = '...'", which is all a user needs.
std::string hdf5_reason() {
  std::string desc;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_innermost, &desc);
  H5Eclear2(H5E_DEFAULT);
  const std::string key = "error message = '";
  if (auto p = desc.find(key); p != std::string::npos) {
    p += key.size();
    if (auto q = desc.find('\'', p); q != std::string::npos) return desc.substr(p, q - p);
  }
  return desc;
}

// Variable-length UTF-8 strings: h5py reads them as str, h5dump prints them plainly, and
// their bytes live in the global heap, so long script texts fit past the 64 KiB header limit.
Hid vlen_utf8_type() {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (type.valid()) {
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
  }
  return type;
}

// Group creation properties: links kept in creation order (h5py lists frames 0,1,2,... and
// columns as logged) and compact in the group's own header, which is sized for
// `expected_links` so that adding one rewrites that header in place.
Hid group_plist(unsigned expected_links, unsigned max_compact, unsigned name_len) {
  Hid gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  if (gcpl.valid()) {
    H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
    H5Pset_link_phase_change(gcpl.get(), max_compact, std::min(6u, max_compact));
    H5Pset_est_link_info(gcpl.get(), std::min(expected_links, max_compact), name_len);
  }
  return gcpl;
}

// Deletes attribute `name` if present, so a new one of any type can take its place.
bool drop_attribute(hid_t obj, const std::string& name) {
  const htri_t exists = H5Aexists(obj, name.c_str());
  return exists == 0 || (exists > 0 && H5Adelete(obj, name.c_str()) >= 0);
}

// Writes a scalar attribute of file type `file_type` from memory of type `mem_type`.
bool write_scalar_attribute(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type, const void* value) {
  if (!drop_attribute(obj, name)) return false;
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  if (!space.valid()) return false;
  Hid attr(H5Acreate2(obj, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  return attr.valid() && H5Awrite(attr.get(), mem_type, value) >= 0;
}

bool write_string_attribute(hid_t obj, const std::string& name, const std::string& value) {
  Hid type = vlen_utf8_type();
  const char* text = value.c_str();
  return type.valid() && write_scalar_attribute(obj, name, type.get(), type.get(), &text);
}

// 1-D array of strings, for the ordered column list of a series.
bool write_string_list_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  if (!drop_attribute(obj, name)) return false;
  Hid type = vlen_utf8_type();
  const hsize_t n = values.size();
  Hid space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (!type.valid() || !space.valid()) return false;
  Hid attr(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  std::vector<const char*> texts;
  for (const auto& v : values) texts.push_back(v.c_str());
  return attr.valid() && H5Awrite(attr.get(), type.get(), texts.data()) >= 0;
}

// One chunk of quiet NaNs as little-endian float64 bytes (the columns' file type), for
// pre-allocating the chunk a column grows into next.
const std::vector<unsigned char>& nan_chunk() {
  static const std::vector<unsigned char> bytes = [] {
    std::vector<unsigned char> b(kChunkRows * 8, 0);
    for (std::size_t i = 0; i < kChunkRows; ++i) {
      b[8 * i + 6] = 0xF8;
      b[8 * i + 7] = 0x7F;
    }
    return b;
  }();
  return bytes;
}

}  // namespace

// One series table: columns fixed by the first row, rows buffered until flush().
struct Series {
  std::string name;
  Hid group;            // made at the first flush with rows...
  bool linked = false;  // ...and reachable as /series/<name> once its first rows are written
  std::vector<std::string> columns;
  std::unordered_map<std::string, std::size_t> index;  // column name -> position
  std::vector<Hid> datasets;
  std::vector<std::vector<double>> pending;  // per column: rows pending_base, pending_base+1, ...
  std::size_t pending_base = 0;              // row number of pending[c][0]
  std::size_t flushed = 0;                   // rows visible on disk
};

// Declared in this order so handles close children first and the file last.
struct H5Run::Impl {
  std::string path;
  Hid file;
  Hid meta;
  Hid series_root;
  Hid frames_root;
  Hid walls_root;
  Hid bodies_root;
  std::vector<Series> series;
  std::unordered_map<std::string, int> series_ids;
  int frames = 0;
  std::size_t pending_values = 0;
  std::chrono::steady_clock::time_point last_flush = std::chrono::steady_clock::now();
  std::vector<CatalogFrame> catalog;  // what each frame holds, for the sidecar
  bool xdmf_stale = false;            // frames changed since the sidecar was written
  std::chrono::steady_clock::time_point last_xdmf{};
  // datasets written with `share`, by a hash of their type, shape and bytes -> their paths
  std::unordered_map<std::uint64_t, std::vector<std::string>> shared;

  // Throws "<path>: cannot <what>: <hdf5 reason>".
  [[noreturn]] void fail(const std::string& what) const {
    const std::string reason = hdf5_reason();
    throw Error(path + ": cannot " + what + (reason.empty() ? "" : ": " + reason));
  }

  // HDF5 link names: '/' would silently nest groups and "." names the parent.
  void check_name(const std::string& kind, const std::string& name) const {
    if (name.empty() || name == "." || name.find('/') != std::string::npos)
      throw Error(path + ": invalid " + kind + " name '" + name + "' (must be non-empty, without '/')");
  }

  Series& series_at(int id) {
    if (id < 0 || static_cast<std::size_t>(id) >= series.size()) throw Error(path + ": no series with id " + std::to_string(id));
    return series[static_cast<std::size_t>(id)];
  }
  const Series& series_at(int id) const { return const_cast<Impl*>(this)->series_at(id); }

  // Ends every burst of library calls: afterwards the file on disk is complete.
  void sync() {
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail("flush the file");
  }

  // Rule 2: a finished, flushed anonymous object becomes reachable in a burst of its own.
  void link_in(hid_t object, hid_t parent, const std::string& name, const std::string& where) {
    sync();
    if (H5Olink(object, parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) fail("link " + where);
    sync();
  }

  Hid open_frame(int k) {
    if (k < 0 || k >= frames) throw Error(path + ": no frame " + std::to_string(k) + " (frames begun: " + std::to_string(frames) + ")");
    const std::string name = std::to_string(k);
    Hid group(H5Gopen2(frames_root.get(), name.c_str(), H5P_DEFAULT), H5Gclose);
    if (!group.valid()) fail("open group /frames/" + name);
    return group;
  }

  // Creates and fills one frame dataset of shape (n) or (n, components), with its unit.
  void write_field(int k, const std::string& name, hid_t file_type, hid_t mem_type, const void* data, std::size_t n, int components,
                   const std::string& unit) {
    check_name("frame field", name);
    if (components < 1) throw Error(path + ": frame field '" + name + "' needs components >= 1, got " + std::to_string(components));
    if (data == nullptr && n > 0) throw Error(path + ": frame field '" + name + "' has no data");
    Hid group = open_frame(k);
    const std::string where = "/frames/" + std::to_string(k) + "/" + name;
    if (H5Lexists(group.get(), name.c_str(), H5P_DEFAULT) > 0)
      throw Error(path + ": frame " + std::to_string(k) + " already has a field '" + name + "'");
    const hsize_t dims[2] = {static_cast<hsize_t>(n), static_cast<hsize_t>(components)};
    Hid space(H5Screate_simple(components == 1 ? 1 : 2, dims, nullptr), H5Sclose);
    if (!space.valid()) fail("make the dataspace of " + where);
    Hid dset(H5Dcreate_anon(file.get(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    if (!dset.valid()) fail("create dataset " + where);
    // An empty selection needs no write (and HDF5 rejects a null buffer).
    if (n > 0 && H5Dwrite(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) fail("write dataset " + where);
    if (!write_string_attribute(dset.get(), "unit", unit)) fail("write the unit of " + where);
    link_in(dset.get(), group.get(), name, where);
    std::vector<std::size_t> shape{n};
    if (components > 1) shape.push_back(static_cast<std::size_t>(components));
    catalog[static_cast<std::size_t>(k)].datasets.push_back({where, file_type == H5T_IEEE_F64LE ? 'f' : 'l', shape});
    xdmf_stale = true;
  }

  // One dataset of a frame group, unlinked (or an earlier one with the same bytes, for `share`).
  // `where` is the path it will have; `kept` collects the hash a new shared dataset goes under.
  Hid make_dataset(const DatasetSpec& d, const std::string& where, char& kind, std::vector<std::pair<std::uint64_t, std::string>>& kept) {
    std::size_t count = 1;
    for (std::size_t x : d.dims) count *= x;
    if (d.dims.empty() || d.dims.size() > 3) throw Error(path + ": dataset " + where + " needs 1 to 3 dimensions");
    const int given = (d.f64.empty() ? 0 : 1) + (d.i64.empty() ? 0 : 1) + (d.i32.empty() ? 0 : 1);
    if (given > 1) throw Error(path + ": dataset " + where + " has values of more than one type");
    kind = !d.i64.empty() ? 'l' : (!d.i32.empty() ? 'i' : 'f');
    const std::size_t have = kind == 'f' ? d.f64.size() : (kind == 'l' ? d.i64.size() : d.i32.size());
    if (have != count && !(have == 0 && count == 0))
      throw Error(path + ": dataset " + where + " has " + std::to_string(have) + " values for shape (" + std::to_string(count) + ")");
    const hid_t file_type = kind == 'f' ? H5T_IEEE_F64LE : (kind == 'l' ? H5T_STD_I64LE : H5T_STD_I32LE);
    const hid_t mem_type = kind == 'f' ? H5T_NATIVE_DOUBLE : (kind == 'l' ? H5T_NATIVE_LLONG : H5T_NATIVE_INT);
    const void* data = kind == 'f' ? static_cast<const void*>(d.f64.data()) : (kind == 'l' ? static_cast<const void*>(d.i64.data()) : d.i32.data());
    const std::size_t bytes = count * (kind == 'i' ? 4 : 8);
    std::uint64_t hash = 0;
    if (d.share && count > 0) {
      // FNV-1a over kind, shape and bytes; a candidate is read back and compared before it is linked
      hash = 1469598103934665603ull;
      const auto mix = [&](const void* p, std::size_t len) {
        for (std::size_t i = 0; i < len; ++i) hash = (hash ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
      };
      mix(&kind, 1);
      for (std::size_t x : d.dims) mix(&x, sizeof x);
      mix(data, bytes);
      if (auto it = shared.find(hash); it != shared.end()) {
        std::vector<unsigned char> back(bytes);
        for (const std::string& other : it->second) {
          Hid old(H5Dopen2(file.get(), other.c_str(), H5P_DEFAULT), H5Dclose);
          if (!old.valid()) continue;
          Hid space(H5Dget_space(old.get()), H5Sclose);
          std::vector<hsize_t> dims(d.dims.size());
          if (H5Sget_simple_extent_ndims(space.get()) != static_cast<int>(dims.size())) continue;
          H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
          if (!std::equal(dims.begin(), dims.end(), d.dims.begin())) continue;
          if (H5Dread(old.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data()) >= 0 && std::memcmp(back.data(), data, bytes) == 0) return old;
        }
        H5Eclear2(H5E_DEFAULT);
      }
    }
    std::vector<hsize_t> dims(d.dims.begin(), d.dims.end());
    Hid space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
    if (!space.valid()) fail("make the dataspace of " + where);
    Hid dset(H5Dcreate_anon(file.get(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    if (!dset.valid()) fail("create dataset " + where);
    if (count > 0 && H5Dwrite(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) fail("write dataset " + where);
    if (!write_string_attribute(dset.get(), "unit", d.unit)) fail("write the unit of " + where);
    if (d.share && count > 0) kept.emplace_back(hash, where);
    return dset;
  }

  // A frame group and everything in it, unlinked; its datasets go into `cat` by path.
  Hid build_group(const GroupSpec& g, const std::string& where, CatalogFrame& cat, std::vector<std::pair<std::uint64_t, std::string>>& kept) {
    const auto links = static_cast<unsigned>(std::min<std::size_t>(g.datasets.size() + g.groups.size(), 65535));
    Hid gcpl = group_plist(links, std::max(8u, links), 16);
    Hid group(H5Gcreate_anon(file.get(), gcpl.get(), H5P_DEFAULT), H5Gclose);
    if (!group.valid()) fail("create group " + where);
    for (const auto& [name, v] : g.numbers)
      if (!write_scalar_attribute(group.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v)) fail("write attribute " + name + " of " + where);
    for (const auto& [name, v] : g.integers)
      if (!write_scalar_attribute(group.get(), name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &v)) fail("write attribute " + name + " of " + where);
    for (const auto& [name, v] : g.strings)
      if (!write_string_attribute(group.get(), name, v)) fail("write attribute " + name + " of " + where);
    for (const DatasetSpec& d : g.datasets) {
      check_name("dataset", d.name);
      const std::string at = where + "/" + d.name;
      char kind = 'f';
      Hid dset = make_dataset(d, at, kind, kept);
      if (H5Olink(dset.get(), group.get(), d.name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) fail("link " + at);
      cat.datasets.push_back({at, kind, d.dims});
    }
    for (const GroupSpec& sub : g.groups) {
      check_name("group", sub.name);
      Hid child = build_group(sub, where + "/" + sub.name, cat, kept);
      if (H5Olink(child.get(), group.get(), sub.name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) fail("link " + where + "/" + sub.name);
    }
    return group;
  }

  // The sidecar, written whole under a temporary name and renamed, so it is never half a file.
  void write_sidecar() {
    if (catalog.empty()) return;
    const std::string xmf = xdmf_name(path), tmp = xmf + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << xdmf_text(catalog, std::filesystem::path(path).filename().string());
      if (!out) throw Error("cannot write " + tmp + ": " + std::strerror(errno));
    }
    std::error_code ec;
    std::filesystem::rename(tmp, xmf, ec);
    if (ec) throw Error("cannot write " + xmf + ": " + ec.message());
    xdmf_stale = false;
    last_xdmf = std::chrono::steady_clock::now();
  }
  void sidecar_if_due() {
    if (!xdmf_stale) return;
    const std::chrono::duration<double> since = std::chrono::steady_clock::now() - last_xdmf;
    if (xdmf_stale && since.count() >= kXdmfSeconds) write_sidecar();
  }
  static std::string xdmf_name(const std::string& h5) { return std::filesystem::path(h5).replace_extension(".xmf").string(); }

  // Makes a series' objects once its columns are known: an anonymous group sized for exactly
  // these columns, with empty NaN-filled column datasets and the column list. flush_series
  // links it under /series after writing its first rows. Nothing is kept unless all succeeded.
  void create_series_objects(Series& s) {
    const std::string where = "/series/" + s.name;
    const auto n_cols = static_cast<unsigned>(std::min<std::size_t>(s.columns.size(), 65535));
    std::size_t longest = 1;
    for (const auto& c : s.columns) longest = std::max(longest, c.size());
    Hid gcpl = group_plist(n_cols, std::max(8u, n_cols), static_cast<unsigned>(std::min<std::size_t>(longest, 255)));
    Hid group(H5Gcreate_anon(file.get(), gcpl.get(), H5P_DEFAULT), H5Gclose);
    if (!group.valid()) fail("create group " + where);

    const hsize_t zero = 0;
    const hsize_t unlimited = H5S_UNLIMITED;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Hid space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
    Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (!space.valid() || !dcpl.valid() || H5Pset_chunk(dcpl.get(), 1, &kChunkRows) < 0 || H5Pset_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, &nan) < 0)
      fail("set up the columns of " + where);
    std::vector<Hid> datasets;
    for (const auto& col : s.columns) {
      Hid dset(H5Dcreate_anon(file.get(), H5T_IEEE_F64LE, space.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
      if (!dset.valid() || H5Olink(dset.get(), group.get(), col.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) fail("create dataset " + where + "/" + col);
      datasets.push_back(std::move(dset));
    }
    if (!write_string_list_attribute(group.get(), "columns", s.columns)) fail("write the column list of " + where);
    s.group = std::move(group);
    s.datasets = std::move(datasets);
  }

  // Writes the buffered rows of one series, one chunk's worth per burst: the extent only grows
  // within chunks already on disk, and filling a chunk to its end allocates the next one
  // (beyond the extent, so invisible) in the same burst. A new series is linked in after its
  // first burst. A failure leaves `flushed` at the last whole burst; a later flush resumes.
  void flush_series(Series& s) {
    const std::size_t total = s.pending_base + (s.pending.empty() ? 0 : s.pending[0].size());
    if (s.flushed < total && !s.group.valid()) create_series_objects(s);
    while (s.flushed < total) {
      const hsize_t start = s.flushed;
      const hsize_t end = std::min<hsize_t>(total, (start / kChunkRows + 1) * kChunkRows);
      const hsize_t count = end - start;
      Hid mem(H5Screate_simple(1, &count, nullptr), H5Sclose);
      if (!mem.valid()) fail("make a memory dataspace for series '" + s.name + "'");
      for (std::size_t c = 0; c < s.columns.size(); ++c) {
        const std::string where = "/series/" + s.name + "/" + s.columns[c];
        const hid_t dset = s.datasets[c].get();
        const double* rows = s.pending[c].data() + (start - s.pending_base);
        if (H5Dset_extent(dset, &end) < 0) fail("extend dataset " + where);
        Hid file_space(H5Dget_space(dset), H5Sclose);
        if (!file_space.valid() || H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
            H5Dwrite(dset, H5T_NATIVE_DOUBLE, mem.get(), file_space.get(), H5P_DEFAULT, rows) < 0)
          fail("write dataset " + where);
        if (end % kChunkRows == 0 && H5Dwrite_chunk(dset, H5P_DEFAULT, 0, &end, nan_chunk().size(), nan_chunk().data()) < 0)
          fail("allocate the next chunk of " + where);
      }
      if (s.linked) {
        sync();
      } else {
        link_in(s.group.get(), series_root.get(), s.name, "/series/" + s.name);
        s.linked = true;
      }
      s.flushed = end;
    }
    for (auto& col : s.pending) col.clear();
    s.pending_base = total;
  }
};

H5Run::H5Run(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  // Failures become scree::Error messages; HDF5's own stack dumps on stderr would only confuse.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);

  // No writer lock: HDF5 1.10's exclusive lock would stop h5py/h5dump reading a running file.
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
  if (fapl.valid()) H5Pset_file_locking(fapl.get(), false, true);
#endif
  // Built under a temporary name and renamed once whole, so that `path` never names a file
  // HDF5 cannot open, even if the run dies inside this constructor. The old file goes first,
  // as a truncating create would, so a dead start cannot pass off the last run's file as its own.
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string partial = path + ".partial";
  if (fs::is_regular_file(path, ec)) fs::remove(path, ec);
  if (const std::string xmf = Impl::xdmf_name(path); xmf != path && fs::is_regular_file(xmf, ec)) fs::remove(xmf, ec);
  impl_->file = Hid(H5Fcreate(partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!impl_->file.valid()) {
    std::string reason = hdf5_reason();
    const auto dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec)) reason = "directory '" + dir.string() + "' does not exist";
    throw Error("cannot create " + path + (reason.empty() ? "" : ": " + reason));
  }
  try {
    // Headers sized for typical runs (64 series, 1024 frames) so links are added in place.
    const auto make_root = [&](const char* name, unsigned expected, unsigned max_compact, unsigned name_len) {
      Hid gcpl = group_plist(expected, max_compact, name_len);
      Hid group(H5Gcreate2(impl_->file.get(), name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
      if (!group.valid()) impl_->fail(std::string("create group /") + name);
      return group;
    };
    impl_->meta = make_root("meta", 0, 8, 8);
    impl_->series_root = make_root("series", 64, 1024, 16);
    impl_->frames_root = make_root("frames", 1024, 16384, 6);
    impl_->walls_root = make_root("walls", 1024, 16384, 6);
    impl_->bodies_root = make_root("bodies", 1024, 16384, 6);
    impl_->sync();
    // A directory in the way must fail like a plain create would, not be replaced.
    if (fs::is_directory(path, ec)) throw Error("cannot create " + path + ": Is a directory");
    fs::rename(partial, path, ec);
    if (ec) throw Error("cannot create " + path + ": " + ec.message());
  } catch (...) {
    // Leave no half-made file behind.
    impl_.reset();
    fs::remove(partial, ec);
    throw;
  }
}

H5Run::~H5Run() {
  // The last rows matter most (the run may have just diverged), but a destructor must not throw.
  try {
    flush();
  } catch (...) {
  }
  try {
    if (impl_->xdmf_stale) impl_->write_sidecar();
  } catch (...) {
  }
}

const std::string& H5Run::path() const { return impl_->path; }

void H5Run::meta_string(const std::string& name, const std::string& value) {
  if (name.empty()) throw Error(impl_->path + ": empty /meta attribute name");
  if (!write_string_attribute(impl_->meta.get(), name, value)) impl_->fail("write attribute /meta/" + name);
  impl_->sync();
}

void H5Run::meta_number(const std::string& name, double value) {
  if (name.empty()) throw Error(impl_->path + ": empty /meta attribute name");
  if (!write_scalar_attribute(impl_->meta.get(), name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value)) impl_->fail("write attribute /meta/" + name);
  impl_->sync();
}

int H5Run::series(const std::string& name) {
  // Only registered here: the group goes on disk with its columns at the first flush with rows.
  if (auto it = impl_->series_ids.find(name); it != impl_->series_ids.end()) return it->second;
  impl_->check_name("series", name);
  Series s;
  s.name = name;
  const int id = static_cast<int>(impl_->series.size());
  impl_->series.push_back(std::move(s));
  impl_->series_ids.emplace(name, id);
  return id;
}

void H5Run::append(int series_id, const std::vector<std::pair<std::string, double>>& row) {
  Series& s = impl_->series_at(series_id);
  const std::string where = impl_->path + ": series '" + s.name + "'";
  std::vector<std::size_t> slot(row.size());

  if (s.columns.empty()) {
    // First row: validate into temporaries, commit only if the whole row is good.
    if (row.empty()) throw Error(where + ": the first row has no columns");
    std::vector<std::string> columns;
    std::unordered_map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < row.size(); ++i) {
      impl_->check_name("column", row[i].first);
      if (!index.emplace(row[i].first, i).second) throw Error(where + ": column '" + row[i].first + "' given twice in one row");
      columns.push_back(row[i].first);
      slot[i] = i;
    }
    s.columns = std::move(columns);
    s.index = std::move(index);
    s.pending.assign(s.columns.size(), {});
  } else {
    // Later rows: match by name, and report every mismatch at once.
    std::vector<bool> seen(s.columns.size(), false);
    std::string unknown, twice, missing;
    for (std::size_t i = 0; i < row.size(); ++i) {
      auto it = s.index.find(row[i].first);
      if (it == s.index.end()) {
        unknown += (unknown.empty() ? "'" : ", '") + row[i].first + "'";
      } else if (seen[it->second]) {
        twice += (twice.empty() ? "'" : ", '") + row[i].first + "'";
      } else {
        seen[it->second] = true;
        slot[i] = it->second;
      }
    }
    for (std::size_t c = 0; c < s.columns.size(); ++c)
      if (!seen[c]) missing += (missing.empty() ? "'" : ", '") + s.columns[c] + "'";
    if (!unknown.empty() || !twice.empty() || !missing.empty()) {
      std::string msg = where + ": row does not match the columns fixed by its first row";
      if (!missing.empty()) msg += "; missing column(s) " + missing;
      if (!unknown.empty()) msg += "; unknown column(s) " + unknown;
      if (!twice.empty()) msg += "; column(s) given twice " + twice;
      throw Error(msg);
    }
  }
  // Reserve first so a bad_alloc cannot leave columns of unequal length.
  for (auto& col : s.pending) col.reserve(col.size() + 1);
  for (std::size_t i = 0; i < row.size(); ++i) s.pending[slot[i]].push_back(row[i].second);
  impl_->pending_values += row.size();
}

std::size_t H5Run::rows(int series_id) const {
  const Series& s = impl_->series_at(series_id);
  return s.pending_base + (s.pending.empty() ? 0 : s.pending[0].size());
}

const std::vector<std::string>& H5Run::columns(int series_id) const { return impl_->series_at(series_id).columns; }

int H5Run::frame_begin(double time, long long step) {
  const int k = impl_->frames;
  const std::string where = "/frames/" + std::to_string(k);
  // Room for the standard fields and a few of the user's own without growing the header.
  Hid gcpl = group_plist(16, 64, 8);
  Hid group(H5Gcreate_anon(impl_->file.get(), gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!group.valid()) impl_->fail("create group " + where);
  if (!write_scalar_attribute(group.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time) ||
      !write_scalar_attribute(group.get(), "step", H5T_STD_I64LE, H5T_NATIVE_LLONG, &step))
    impl_->fail("write the time and step of " + where);
  impl_->link_in(group.get(), impl_->frames_root.get(), std::to_string(k), where);
  ++impl_->frames;
  impl_->catalog.push_back({time, step, {}});
  impl_->xdmf_stale = true;
  return k;
}

void H5Run::frame_group(const std::string& root, int k, const GroupSpec& spec) {
  if (root != "walls" && root != "bodies") throw Error(impl_->path + ": frame_group: root must be walls or bodies (got '" + root + "')");
  if (k < 0 || k >= impl_->frames)
    throw Error(impl_->path + ": no frame " + std::to_string(k) + " (frames begun: " + std::to_string(impl_->frames) + ")");
  const hid_t parent = root == "walls" ? impl_->walls_root.get() : impl_->bodies_root.get();
  const std::string name = std::to_string(k), where = "/" + root + "/" + name;
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0) throw Error(impl_->path + ": " + where + " was written already");
  CatalogFrame& cat = impl_->catalog[static_cast<std::size_t>(k)];
  GroupSpec g = spec;
  g.numbers.insert(g.numbers.begin(), {"time", cat.time});
  g.integers.insert(g.integers.begin(), {"step", cat.step});
  CatalogFrame added;
  std::vector<std::pair<std::uint64_t, std::string>> kept;
  Hid group = impl_->build_group(g, where, added, kept);
  impl_->link_in(group.get(), parent, name, where);
  for (auto& d : added.datasets) cat.datasets.push_back(std::move(d));
  for (auto& [hash, at] : kept) impl_->shared[hash].push_back(at);
  impl_->xdmf_stale = true;
}

const std::vector<CatalogFrame>& H5Run::catalog() const { return impl_->catalog; }

std::string H5Run::xdmf_path() const { return Impl::xdmf_name(impl_->path); }

void H5Run::write_xdmf() {
  if (impl_->xdmf_stale) impl_->write_sidecar();
}

void H5Run::frame_field(int k, const std::string& name, const double* data, std::size_t n, int components, const std::string& unit) {
  impl_->write_field(k, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, n, components, unit);
}

void H5Run::frame_field_i64(int k, const std::string& name, const long long* data, std::size_t n, const std::string& unit) {
  impl_->write_field(k, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, data, n, 1, unit);
}

void H5Run::frame_integer(int k, const std::string& name, long long value) {
  Hid group = impl_->open_frame(k);
  if (!write_scalar_attribute(group.get(), name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &value))
    impl_->fail("write attribute " + name + " of /frames/" + std::to_string(k));
  impl_->sync();
}

int H5Run::frames() const { return impl_->frames; }

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) {
  // the reflected polynomial 0xEDB88320, one table of 256 entries (zlib's result, bit for bit)
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int b = 0; b < 8; ++b) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

int H5Run::find_series(const std::string& name) const {
  auto it = impl_->series_ids.find(name);
  return it == impl_->series_ids.end() ? -1 : it->second;
}

std::vector<double> H5Run::column(int series_id, const std::string& name) {
  const Series& s0 = impl_->series_at(series_id);
  auto it = s0.index.find(name);
  if (it == s0.index.end()) {
    std::string known;
    for (const auto& c : s0.columns) known += (known.empty() ? "" : ", ") + c;
    throw Error("series '" + s0.name + "' has no column '" + name + "' (columns: " + (known.empty() ? "none yet" : known) + ")");
  }
  flush();
  const Series& s = impl_->series_at(series_id);
  std::vector<double> out(s.flushed);
  if (s.flushed == 0) return out;
  const hsize_t start = 0, count = s.flushed;
  Hid fspace(H5Dget_space(s.datasets[it->second].get()), H5Sclose);
  Hid mspace(H5Screate_simple(1, &count, nullptr), H5Sclose);
  if (!fspace.valid() || !mspace.valid() || H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, &start, nullptr, &count, nullptr) < 0 ||
      H5Dread(s.datasets[it->second].get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, out.data()) < 0)
    impl_->fail("read column '" + name + "' of series '" + s.name + "'");
  return out;
}

namespace {
Hid open_read(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Error("cannot open '" + path + "': no such file");
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_file_locking(fapl.get(), false, true);
  Hid f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!f.valid()) {
    const std::string reason = hdf5_reason();
    throw Error("cannot open '" + path + "' as an HDF5 run file" + (reason.empty() ? "" : ": " + reason));
  }
  return f;
}

herr_t count_link(hid_t, const char*, const H5L_info_t*, void* data) {
  ++*static_cast<int*>(data);
  return 0;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}
}  // namespace

int count_frames(const std::string& path) {
  Hid f = open_read(path);
  if (H5Lexists(f.get(), "frames", H5P_DEFAULT) <= 0) return 0;
  Hid g(H5Gopen2(f.get(), "frames", H5P_DEFAULT), H5Gclose);
  int n = 0;
  if (!g.valid() || H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, count_link, &n) < 0)
    throw Error("cannot read the frames of '" + path + "'");
  return n;
}

FrameData read_frame(const std::string& path, int k) {
  Hid f = open_read(path);
  const int n = count_frames(path);
  const std::string name = "frames/" + std::to_string(k);
  if (k < 0 || H5Lexists(f.get(), "frames", H5P_DEFAULT) <= 0 || H5Lexists(f.get(), name.c_str(), H5P_DEFAULT) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Error("'" + path + "' has no frame " + std::to_string(k) +
                (n == 0 ? " (it holds no frames)" : " (it holds frames 0 to " + std::to_string(n - 1) + ")"));
  }
  Hid g(H5Gopen2(f.get(), name.c_str(), H5P_DEFAULT), H5Gclose);
  FrameData out;
  if (H5Aexists(g.get(), "time") > 0) {
    Hid a(H5Aopen(g.get(), "time", H5P_DEFAULT), H5Aclose);
    H5Aread(a.get(), H5T_NATIVE_DOUBLE, &out.time);
  }
  if (H5Aexists(g.get(), "step") > 0) {
    Hid a(H5Aopen(g.get(), "step", H5P_DEFAULT), H5Aclose);
    H5Aread(a.get(), H5T_NATIVE_LLONG, &out.step);
  }
  // the checksum write_frame left (absent in frames written otherwise: those are not verified)
  long long stored = -1;
  if (H5Aexists(g.get(), "checksum") > 0) {
    Hid a(H5Aopen(g.get(), "checksum", H5P_DEFAULT), H5Aclose);
    if (H5Aread(a.get(), H5T_NATIVE_LLONG, &stored) < 0) stored = -2;
  }
  std::vector<std::pair<std::string, std::vector<unsigned char>>> stored_bytes;  // for the checksum, by name below
  std::vector<std::string> names;
  H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, collect_name, &names);
  for (const std::string& field : names) {
    Hid d(H5Dopen2(g.get(), field.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.valid()) continue;
    Hid space(H5Dget_space(d.get()), H5Sclose);
    // the rank first: H5Sget_simple_extent_dims writes one extent per dimension
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 2) continue;
    hsize_t dims[2] = {0, 1};
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    // a frame's fields are stored uncompressed: an extent far beyond the file's own size is a
    // damaged (or forged) header, refused before anything is allocated for it
    const double values = static_cast<double>(dims[0]) * static_cast<double>(rank == 2 ? dims[1] : 1);
    hsize_t file_bytes = 0;
    H5Fget_filesize(f.get(), &file_bytes);
    if (values * 8 > std::max(64.0 * 1024 * 1024, 1000.0 * static_cast<double>(file_bytes)))
      throw Error(strf("'%s': field '%s' of frame %d claims %.0f values, more than the %llu-byte file can hold: the file is damaged", path.c_str(),
                       field.c_str(), k, values, static_cast<unsigned long long>(file_bytes)));
    std::vector<double> v(static_cast<std::size_t>(values));
    if (!v.empty() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw Error("cannot read field '" + field + "' of frame " + std::to_string(k) + " in '" + path + "'");
    if (stored != -1 && !v.empty()) {
      // the stored bytes, little-endian float64 or int64 as written, after the field's name
      Hid type(H5Dget_type(d.get()), H5Tclose);
      const bool integer = H5Tget_class(type.get()) == H5T_INTEGER;
      std::vector<unsigned char> raw(v.size() * 8);
      if (H5Dread(d.get(), integer ? H5T_STD_I64LE : H5T_IEEE_F64LE, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
        throw Error("cannot read field '" + field + "' of frame " + std::to_string(k) + " in '" + path + "'");
      stored_bytes.emplace_back(field, std::move(raw));
    } else if (stored != -1) {
      stored_bytes.emplace_back(field, std::vector<unsigned char>());
    }
    out.n = static_cast<std::size_t>(dims[0]);
    out.fields.emplace_back(field, std::move(v));
  }
  // the datasets in name order (byte order), each its name then its bytes (write_frame's recipe)
  std::sort(stored_bytes.begin(), stored_bytes.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::uint32_t crc = 0;
  for (const auto& [field, bytes] : stored_bytes) {
    crc = crc32(field.data(), field.size(), crc);
    crc = crc32(bytes.data(), bytes.size(), crc);
  }
  if (stored != -1 && static_cast<long long>(crc) != stored)
    throw Error(
        strf("'%s': frame %d is damaged: its data do not match the checksum written with them (stored %lld, computed %lu), so it is "
             "not drawn; the other frames may still be whole",
             path.c_str(), k, stored, static_cast<unsigned long>(crc)));
  return out;
}

std::string read_meta_string(const std::string& path, const std::string& name) {
  Hid f = open_read(path);
  if (H5Lexists(f.get(), "meta", H5P_DEFAULT) <= 0) return "";
  Hid g(H5Gopen2(f.get(), "meta", H5P_DEFAULT), H5Gclose);
  if (H5Aexists(g.get(), name.c_str()) <= 0) return "";
  Hid a(H5Aopen(g.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
  Hid type = vlen_utf8_type();
  char* text = nullptr;
  if (H5Aread(a.get(), type.get(), &text) < 0 || !text) return "";
  std::string s = text;
  H5free_memory(text);
  return s;
}

SeriesData read_series(const std::string& path, const std::string& name) {
  Hid f = open_read(path);
  const std::string where = "series/" + name;
  std::vector<std::string> held;
  if (H5Lexists(f.get(), "series", H5P_DEFAULT) > 0) {
    Hid root(H5Gopen2(f.get(), "series", H5P_DEFAULT), H5Gclose);
    if (root.valid()) H5Literate(root.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &held);
  }
  if (name.empty() || name.find('/') != std::string::npos || std::find(held.begin(), held.end(), name) == held.end()) {
    H5Eclear2(H5E_DEFAULT);
    std::string list;
    for (const auto& h : held) list += (list.empty() ? "" : ", ") + h;
    throw Error("'" + path + "' has no series '" + name + "' (" + (list.empty() ? "it holds none" : "it holds: " + list) + ")");
  }
  Hid g(H5Gopen2(f.get(), where.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) throw Error("cannot open /" + where + " in '" + path + "'");
  SeriesData out;
  // the column order of the "columns" attribute; without one, the datasets by name
  if (H5Aexists(g.get(), "columns") > 0) {
    Hid a(H5Aopen(g.get(), "columns", H5P_DEFAULT), H5Aclose);
    Hid space(H5Aget_space(a.get()), H5Sclose);
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    Hid type = vlen_utf8_type();
    std::vector<char*> texts(static_cast<std::size_t>(std::max<hssize_t>(n, 0)), nullptr);
    if (n > 0 && H5Aread(a.get(), type.get(), texts.data()) < 0) throw Error("cannot read the column list of /" + where + " in '" + path + "'");
    for (char* t : texts) {
      if (t) out.columns.emplace_back(t);
      H5free_memory(t);
    }
  } else {
    H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &out.columns);
  }
  std::size_t rows = std::numeric_limits<std::size_t>::max();
  for (const std::string& c : out.columns) {
    Hid d(H5Dopen2(g.get(), c.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.valid()) throw Error("cannot read column '" + c + "' of /" + where + " in '" + path + "'");
    Hid space(H5Dget_space(d.get()), H5Sclose);
    std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(H5Sget_simple_extent_npoints(space.get()), 0)));
    if (!v.empty() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      throw Error("cannot read column '" + c + "' of /" + where + " in '" + path + "'");
    rows = std::min(rows, v.size());
    out.values.push_back(std::move(v));
  }
  for (auto& v : out.values) v.resize(rows);
  return out;
}

void H5Run::flush() {
  for (auto& s : impl_->series) impl_->flush_series(s);
  impl_->pending_values = 0;
  impl_->sync();
  impl_->last_flush = std::chrono::steady_clock::now();
  impl_->sidecar_if_due();
}

void H5Run::maybe_flush(double wall_seconds) {
  impl_->sidecar_if_due();
  if (impl_->pending_values == 0) return;
  const std::chrono::duration<double> since = std::chrono::steady_clock::now() - impl_->last_flush;
  if (since.count() > wall_seconds || impl_->pending_values >= kMaxPendingValues) flush();
}

}  // namespace scree::io
