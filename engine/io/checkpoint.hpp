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

 private:
  void need(std::size_t n) const {
    if (n > buf_.size() - pos_) fail();
  }
  [[noreturn]] void fail() const { throw Error(what_ + ": the state ends early (a damaged or incompatible checkpoint)"); }
  const std::vector<unsigned char>& buf_;
  std::string what_;
  std::size_t pos_ = 0;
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
