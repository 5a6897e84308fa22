#pragma once
// Errors raised by the engine. The Lua host turns them into `script.lua:LINE: message`.
#include <stdexcept>
#include <string>

namespace scree {

/// A user-facing error: bad input, a failed file operation, a diverging run.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A limit the host set on the run (a number of balls, wall time, memory) is reached, or the
/// process was asked to stop (a signal). Not a mistake in the script: the host stops the run
/// cleanly, keeping what it wrote, instead of letting the script catch it.
class LimitReached : public Error {
 public:
  explicit LimitReached(const std::string& what) : Error(what) {}
};

}  // namespace scree
