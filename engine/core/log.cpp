#include "engine/core/log.hpp"

#include <cstdarg>
#include <cstdio>
#include <mutex>

namespace scree {
namespace {
std::function<void(LogLevel, const std::string&)>& sink_ref() {
  static std::function<void(LogLevel, const std::string&)> sink = [](LogLevel level, const std::string& text) {
    std::fprintf(stderr, "%s%s\n", level == LogLevel::warn ? "warning: " : "", text.c_str());
  };
  return sink;
}
std::mutex log_mutex;
}  // namespace

void log_line(LogLevel level, const std::string& text) {
  std::lock_guard<std::mutex> lock(log_mutex);
  if (sink_ref()) sink_ref()(level, text);
}

std::function<void(LogLevel, const std::string&)> set_log_sink(std::function<void(LogLevel, const std::string&)> sink) {
  std::lock_guard<std::mutex> lock(log_mutex);
  auto old = sink_ref();
  sink_ref() = std::move(sink);
  return old;
}

std::string strf(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list ap2;
  va_copy(ap2, ap);
  const int n = std::vsnprintf(nullptr, 0, fmt, ap);
  va_end(ap);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, fmt, ap2);
  va_end(ap2);
  return out;
}

}  // namespace scree
