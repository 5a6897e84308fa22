#pragma once
// The engine's log: info and warnings go to a sink the host sets (stderr by default).
#include <functional>
#include <string>

namespace scree {

enum class LogLevel { info, warn };

/// Send a line to the current log sink.
void log_line(LogLevel level, const std::string& text);
/// Replace the sink (the Lua host and tests capture lines this way); returns the previous one.
std::function<void(LogLevel, const std::string&)> set_log_sink(std::function<void(LogLevel, const std::string&)> sink);
/// printf-style formatting into a std::string.
std::string strf(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace scree
