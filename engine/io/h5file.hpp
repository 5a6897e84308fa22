#pragma once
// The one HDF5 file per run: /meta attributes, /series tables, /frames snapshots with the
// /walls and /bodies of each frame, and the XDMF sidecar that lets ParaView open it.
// Schema and crash behaviour: docs/hdf5.md.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace scree::io {

/// A frame read back from a run file (scree render): its fields by name, row-major.
struct FrameData {
  double time = 0;
  long long step = 0;
  std::size_t n = 0;
  std::vector<std::pair<std::string, std::vector<double>>> fields;  ///< name -> n * components values
  const std::vector<double>* field(const std::string& name) const {
    for (const auto& [k, v] : fields)
      if (k == name) return &v;
    return nullptr;
  }
};
/// CRC-32 of `n` bytes, continuing from `crc` (zlib's crc32: the same polynomial, start and result).
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);
/// Number of frames in a run file; throws naming the file if it cannot be read.
int count_frames(const std::string& path);
/// Frame k of a run file, every field as float64; throws naming the file and the frames it holds,
/// or naming the frame when its data do not match its checksum attribute (docs/hdf5.md).
FrameData read_frame(const std::string& path, int k);
/// A string attribute of /meta ("" if absent).
std::string read_meta_string(const std::string& path, const std::string& name);

/// A series read back from a run file: its columns in their stored order, each as float64.
struct SeriesData {
  std::vector<std::string> columns;         ///< the order of the "columns" attribute
  std::vector<std::vector<double>> values;  ///< values[c][row], every column the same length
};
/// Series /series/<name> of a run file. Columns of unequal length (a run killed inside a flush)
/// are cut to the shortest. Throws naming the file and the series it holds when there is none
/// of that name.
SeriesData read_series(const std::string& path, const std::string& name);

/// One dataset of a group written by H5Run::frame_group: row-major values of one kind.
struct DatasetSpec {
  std::string name;
  std::vector<std::size_t> dims;  ///< 1 to 3 dimensions; their product is the number of values
  std::vector<double> f64;        ///< float64 values, or
  std::vector<long long> i64;     ///< int64 values, or
  std::vector<int> i32;           ///< int32 values (exactly one of the three is used)
  std::string unit;               ///< its "unit" attribute (empty for labels and indices)
  /// Link an earlier dataset holding the same bytes instead of writing a copy (a fixed mesh's
  /// vertices, any mesh's triangles): HDF5 stores it once and every path reads it.
  bool share = false;
};

/// A group written by H5Run::frame_group: attributes, datasets and subgroups.
struct GroupSpec {
  std::string name;
  std::vector<std::pair<std::string, double>> numbers;       ///< float64 attributes
  std::vector<std::pair<std::string, long long>> integers;   ///< int64 attributes
  std::vector<std::pair<std::string, std::string>> strings;  ///< UTF-8 string attributes
  std::vector<DatasetSpec> datasets;
  std::vector<GroupSpec> groups;
};

/// What a run file holds per frame, for the XDMF sidecar: every dataset written under
/// /frames/<k>, /walls/<k> and /bodies/<k>, by its full path.
struct CatalogDataset {
  std::string path;               ///< e.g. /frames/3/pos, /walls/3/mesh_2/points
  char kind = 'f';                ///< 'f' float64, 'l' int64, 'i' int32
  std::vector<std::size_t> dims;  ///< its shape
};
struct CatalogFrame {
  double time = 0;
  long long step = 0;
  std::vector<CatalogDataset> datasets;
};

/// One HDF5 output file for a run (docs/hdf5.md).
///
/// Crash safety: series rows are buffered in memory and only reach the file in flush(); every
/// call that touches the HDF5 library ends with a global H5Fflush, and HDF5 writes nothing
/// between calls, so a run killed at any moment outside such a burst leaves a file that opens
/// and holds everything up to the last flush. Not thread-safe: use from one thread.
/// Every failure throws scree::Error naming the file and what failed.
class H5Run {
 public:
  /// Creates (or truncates) the file at `path` with empty /meta, /series, /frames, /walls and
  /// /bodies groups; removes a sidecar left by an earlier run of the same name.
  /// The directory must exist. File locking is off for the writer so that h5py/h5dump can
  /// read the file while the run goes.
  explicit H5Run(const std::string& path);
  /// Flushes buffered rows, writes the XDMF sidecar and closes the file; never throws (a failed
  /// last flush is lost).
  ~H5Run();
  H5Run(const H5Run&) = delete;
  H5Run& operator=(const H5Run&) = delete;

  /// The path the file was created at, as given.
  const std::string& path() const;

  /// Sets UTF-8 string attribute `name` on /meta, replacing any attribute of that name.
  void meta_string(const std::string& name, const std::string& value);
  /// Sets float64 attribute `name` on /meta, replacing any attribute of that name.
  void meta_number(const std::string& name, double value);

  /// Opens or creates the series table /series/<name>; the same name gives the same id.
  int series(const std::string& name);
  /// Buffers one row of (column, value) pairs. The first row fixes the column set and order;
  /// later rows must name exactly those columns, in any order, or this throws naming the
  /// missing and unknown columns. Nothing touches the file until flush().
  void append(int series_id, const std::vector<std::pair<std::string, double>>& row);
  /// Rows appended to the series so far, buffered ones included.
  std::size_t rows(int series_id) const;
  /// Column names of the series in their fixed order (empty before the first row).
  const std::vector<std::string>& columns(int series_id) const;
  /// The id of series `name`, or -1 if the run has no series of that name.
  int find_series(const std::string& name) const;
  /// Every value of one column so far (flushes first); throws naming the known columns.
  std::vector<double> column(int series_id, const std::string& name);

  /// Starts snapshot /frames/<k> with attributes time [s] and step; returns k = 0, 1, 2, ...
  /// Written and flushed at once.
  int frame_begin(double time, long long step);
  /// Writes float64 field `name` of frame k: shape (n) when components == 1, else
  /// (n, components), row-major; `unit` goes in its "unit" attribute. Flushed at once.
  void frame_field(int k, const std::string& name, const double* data, std::size_t n, int components, const std::string& unit);
  /// Writes int64 field `name` of frame k, shape (n), with "unit" attribute `unit`
  /// (empty for labels such as ids). Flushed at once.
  void frame_field_i64(int k, const std::string& name, const long long* data, std::size_t n, const std::string& unit = "");
  /// Sets int64 attribute `name` on /frames/<k> (write_frame's checksum). Flushed at once.
  void frame_integer(int k, const std::string& name, long long value);
  /// Number of frames begun so far.
  int frames() const;
  /// Writes group /<root>/<k> (root "walls" or "bodies"; spec.name is ignored) for frame k with
  /// attributes time and step as /frames/<k> has them, then the spec's attributes, datasets and
  /// subgroups. Built unlinked and linked when complete, so a reader sees all of it or none;
  /// flushed at once.
  void frame_group(const std::string& root, int k, const GroupSpec& spec);
  /// What each frame holds so far (the sidecar is made from it).
  const std::vector<CatalogFrame>& catalog() const;
  /// The XDMF sidecar's path: the run file's with the extension .xmf (out/run.h5 -> out/run.xmf).
  std::string xdmf_path() const;
  /// Rewrites the XDMF sidecar now if frames were added since it was last written.
  void write_xdmf();

  /// Writes all buffered series rows, then flushes the whole file to the OS (H5Fflush). The
  /// XDMF sidecar is rewritten too when frames were added and 2 s of wall time passed since it
  /// last was (the destructor always brings it up to date).
  void flush();
  /// Flushes if rows are buffered and more than `wall_seconds` of wall time passed since the
  /// last flush, or if the buffer has grown large, and brings a sidecar that is 2 s behind up to
  /// date; cheap to call every step.
  void maybe_flush(double wall_seconds = 2.0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scree::io
