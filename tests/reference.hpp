#pragma once
// Reference values computed from the formulas by tools/reference_values.py into
// tests/data/reference_values.csv (never from Scree's output). A missing file or key fails the
// test; `tools/reference_values.py --check` (ctest `reference_data`) fails when it is stale.
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace scree::test {

inline const std::map<std::string, double>& reference_table() {
  static const std::map<std::string, double> table = [] {
    std::map<std::string, double> t;
    std::ifstream f(std::string(SCREE_SOURCE_DIR) + "/tests/data/reference_values.csv");
    std::string line;
    while (std::getline(f, line)) {
      if (line.empty() || line[0] == '#' || line.rfind("table,", 0) == 0) continue;
      const auto a = line.find(','), b = line.rfind(',');
      if (a == std::string::npos || a == b) continue;
      t[line.substr(0, b)] = std::stod(line.substr(b + 1));
    }
    return t;
  }();
  return table;
}

/// The value of `table` at `key` (keys as the script writes them: %g for numbers).
inline double reference(const std::string& table, const std::string& key) {
  const auto& t = reference_table();
  if (t.empty()) FAIL("tests/data/reference_values.csv is missing: run tools/reference_values.py --regenerate");
  const auto it = t.find(table + "," + key);
  if (it == t.end()) FAIL("tests/data/reference_values.csv has no " << table << " at " << key << ": run tools/reference_values.py --regenerate");
  return it->second;
}

inline double reference(const std::string& table, double key) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", key);
  return reference(table, std::string(b));
}

}  // namespace scree::test
