#pragma once
// The option-table schema of every Lua call. The validator, `scree help` and docs/lua-api.md
// are all generated from these rows, so they cannot disagree.
#include <string>
#include <string_view>
#include <vector>

namespace scree::lua {

/// Accepted Lua types of an option.
enum class OptType { number, integer, string, boolean, vec3, table, function, material, number_or_auto, any };

/// One key of an option table.
struct OptSpec {
  std::string_view key;
  OptType type;
  bool required;
  double lo, hi;          ///< accepted range for numbers
  bool lo_open, hi_open;  ///< exclusive bounds
  std::string_view doc;
};

/// One documented call.
struct CallSpec {
  std::string_view name;       ///< e.g. "ball"
  std::string_view signature;  ///< e.g. "w:ball{ ... } -> ball"
  std::string_view doc;
  std::vector<OptSpec> opts;
};

/// Every call, in documentation order.
const std::vector<CallSpec>& calls();
/// One call's spec; nullptr if unknown.
const CallSpec* find_call(std::string_view name);
/// Text of `scree help` (topic empty: the index) or `scree help <topic>`.
std::string help_text(std::string_view topic);
/// The whole API reference as Markdown (docs/lua-api.md).
std::string reference_markdown();

}  // namespace scree::lua
