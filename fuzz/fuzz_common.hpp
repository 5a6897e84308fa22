#pragma once
// What the fuzz targets share: a scratch file per process for readers that take a path, and a
// silenced log.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/core/log.hpp"

namespace scree::fuzz {

/// A file of this process's own (fork mode runs several) in a RAM-backed folder when there is
/// one, rewritten with each input and removed at exit.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& tag) {
    const char* dir = std::getenv("TMPDIR");
    std::string base = dir && *dir ? dir : (std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp");
    path_ = base + "/scree-fuzz-" + tag + "-" + std::to_string(::getpid());
  }
  ~ScratchFile() {
    std::remove(path_.c_str());
    std::remove((path_ + ".tmp").c_str());
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  /// Replace the file's bytes.
  const std::string& write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) std::abort();
    if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Drop log lines (a fuzzer runs millions of inputs).
inline void quiet() {
  set_log_sink([](LogLevel, const std::string&) {});
}

/// Reads an input front to back; past its end every read gives zeros.
class Bytes {
 public:
  Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  bool empty() const { return at_ >= n_; }
  std::uint8_t u8() { return at_ < n_ ? d_[at_++] : 0; }
  template <class T>
  T raw() {
    T v{};
    unsigned char* p = reinterpret_cast<unsigned char*>(&v);
    for (std::size_t i = 0; i < sizeof(T); ++i) p[i] = u8();
    return v;
  }
  /// Up to `most` bytes as a string, its length taken from the input.
  std::string str(std::size_t most) {
    std::size_t len = u8() % (most + 1);
    std::string s;
    while (len-- > 0 && !empty()) s += static_cast<char>(u8());
    return s;
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_, at_ = 0;
};

}  // namespace scree::fuzz
