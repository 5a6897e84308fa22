#pragma once
// Checkpoint files: the complete state of a World as one versioned, checksummed byte stream in an
// HDF5 file (dataset /checkpoint/state with attributes format, version, scree_version, step,
// time, bytes, checksum). Written to a temporary name and renamed, so an existing file is never
// left half-written. The World decides what goes into the stream (engine/world_checkpoint.cpp).
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "engine/core/error.hpp"

namespace scree::io {

/// Plain data that may be copied byte for byte: trivially copyable, or (like Eigen's fixed-size
/// vectors, which declare copy constructors) standard-layout and trivially destructible.
template <class T>
inline constexpr bool kBlittable = std::is_trivially_copyable_v<T> || (std::is_standard_layout_v<T> && std::is_trivially_destructible_v<T>);

/// Bumped whenever the byte layout changes; a file of another version is refused.
inline constexpr std::int64_t kCheckpointVersion = 2;

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(kBlittable<T>, "put: not plain data");
    append(&v, sizeof(T));
  }
  template <class T, class A>
  void put_vec(const std::vector<T, A>& v) {
    static_assert(kBlittable<T>, "put_vec: not plain data");
    put<std::uint64_t>(v.size());
    append(v.data(), v.size() * sizeof(T));
  }
  void put_str(const std::string& s) {
    put<std::uint64_t>(s.size());
    append(s.data(), s.size());
  }
  template <class T>
  void put_opt(const std::optional<T>& o) {
    put<std::uint8_t>(o ? 1 : 0);
    if (o) put(*o);
  }
  const std::vector<unsigned char>& bytes() const { return buf_; }

 private:
  // resize and copy (GCC 12 misreads vector::insert into an empty buffer as an overflow)
  void append(const void* p, std::size_t n) {
    if (n == 0) return;
    const std::size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, p, n);
  }
  std::vector<unsigned char> buf_;
};

class ByteReader {
 public:
  ByteReader(const std::vector<unsigned char>& b, std::string what) : buf_(b), what_(std::move(what)) {}
  template <class T>
  T get() {
    static_assert(kBlittable<T>, "get: not plain data");
    need(sizeof(T));
    T v;
    std::memcpy(static_cast<void*>(&v), buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T, class A>
  void get_vec(std::vector<T, A>& v) {
    const auto n = get<std::uint64_t>();
    if (n > (buf_.size() - pos_) / (sizeof(T) > 0 ? sizeof(T) : 1)) fail();
    v.resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), buf_.data() + pos_, n * sizeof(T));  // an empty vector's data() may be null
    pos_ += n * sizeof(T);
  }
  std::string get_str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(buf_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  template <class T>
  std::optional<T> get_opt() {
    if (get<std::uint8_t>()) return get<T>();
    return std::nullopt;
  }
  bool done() const { return pos_ == buf_.size(); }
  /// What the stream is, for messages ("checkpoint 'FILE'").
  const std::string& what() const { return what_; }

 private:
  void need(std::size_t n) const {
    if (n > buf_.size() - pos_) fail();
  }
  [[noreturn]] void fail() const { throw Error(what_ + ": the state ends early (a damaged or incompatible checkpoint)"); }
  const std::vector<unsigned char>& buf_;
  std::string what_;
  std::size_t pos_ = 0;
};

/// The range checks of a loaded state: every index, count and flag is checked before anything
/// uses it, so that a damaged or forged file (whose checksum was made to match) is refused naming
/// the field and its value instead of being restored. Each check throws scree::Error
/// "WHAT: FIELD = VALUE is out of range: RULE (the file is damaged or was not written by Scree)".
class LoadCheck {
 public:
  explicit LoadCheck(std::string what) : what_(std::move(what)) {}
  const std::string& what() const { return what_; }
  /// Refuse `field` = `value`, which breaks `rule`.
  [[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& rule) const;
  /// Refuse `field`, where `text` says "PART = VALUE is out of range: RULE" (field.PART is named).
  [[noreturn]] void refuse(const std::string& field, const std::string& text) const;
  /// lo <= v < hi.
  void index(const std::string& field, long long v, long long lo, long long hi) const;
  /// lo <= v[k] < hi for every k (named field[k]).
  template <class T>
  void indices(const std::string& field, const std::vector<T>& v, long long lo, long long hi) const {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!(static_cast<long long>(v[k]) >= lo && static_cast<long long>(v[k]) < hi)) index(field + "[" + std::to_string(k) + "]", v[k], lo, hi);
  }
  /// v.size() == n.
  template <class V>
  void size(const std::string& field, const V& v, std::size_t n) const {
    if (v.size() != n) count(field, v.size(), n);
  }
  /// v.size() == n, or v is empty (an array kept only while a feature is on).
  template <class V>
  void size_or_empty(const std::string& field, const V& v, std::size_t n) const {
    if (!v.empty() && v.size() != n) count(field, v.size(), n);
  }
  /// A count that must equal `want`.
  void count(const std::string& field, std::size_t got, std::size_t want) const;
  /// A flag byte, 0 or 1 (a bool read byte for byte).
  void flag(const std::string& field, const void* byte) const;
  /// A finite number (lo <= v when lo is given).
  void finite(const std::string& field, double v, double lo = -kHuge) const;
  /// Every component of each vector finite.
  template <class V>
  void finite_all(const std::string& field, const std::vector<V>& v) const {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!v[k].allFinite()) not_finite(field + "[" + std::to_string(k) + "]", v[k][0], v[k][1], v[k][2]);
  }
  /// Refuse a vector with a non-finite component.
  [[noreturn]] void not_finite(const std::string& field, double x, double y, double z) const;
  /// Compressed rows: `start` empty (no rows) or rows + 1 non-decreasing offsets from 0 to
  /// `entries`; returns the number of rows.
  std::size_t rows(const std::string& field, const std::vector<std::int32_t>& start, std::size_t entries) const;

 private:
  static constexpr double kHuge = 1.7976931348623157e308;
  std::string what_;
};

/// What a script says a checkpoint holds ("bed" = "parabolic", "size" = "small", ...): stored
/// beside the state (attribute /checkpoint/scene) and compared when a script restores it, so that
/// a file saved from another scene is refused with the keys that differ. Kept in key order.
using SceneTags = std::vector<std::pair<std::string, std::string>>;

/// Write `state` to `path` (via path.tmp and a rename). Throws scree::Error naming the file.
void write_checkpoint(const std::string& path, const std::vector<unsigned char>& state, long long step, double time, const SceneTags& scene = {});
/// The scene tags a checkpoint was saved with (empty when it has none). Throws like read_checkpoint.
SceneTags read_checkpoint_scene(const std::string& path);
/// The keys whose values differ between a file's tags and the expected ones, as
/// "key = A in the file, B here" (a key missing on one side reads "(none)"); empty when they agree.
std::string scene_differences(const SceneTags& file, const SceneTags& expected);
/// Read and verify a checkpoint: format, version (refused when not kCheckpointVersion), size and
/// checksum. Throws scree::Error naming the file and what is wrong.
std::vector<unsigned char> read_checkpoint(const std::string& path);

}  // namespace scree::io
