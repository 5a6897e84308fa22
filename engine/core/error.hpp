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

}  // namespace scree
