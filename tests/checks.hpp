#pragma once
// One validation check: a measured value against an expected one with a stated tolerance.
// Every key check of the validation tests goes through here, so that the report
// (docs/validation.md) can list expected, measured and tolerance side by side.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace scree::test {

/// Append one line `case,quantity,expected,measured,tolerance,pass` to the file named by
/// SCREE_VALIDATION_LOG (nothing when unset). tools/validation_report.py reads it.
inline void record(const std::string& name, const std::string& quantity, double expected, double measured, const std::string& tolerance, bool pass) {
  const char* path = std::getenv("SCREE_VALIDATION_LOG");
  if (!path || !*path) return;
  if (FILE* f = std::fopen(path, "a")) {
    std::fprintf(f, "\"%s\",\"%s\",%.10g,%.10g,\"%s\",%d\n", name.c_str(), quantity.c_str(), expected, measured, tolerance.c_str(), pass ? 1 : 0);
    std::fclose(f);
  }
}

inline std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

/// The running Catch test case's name, to label checks.
inline std::string current_test() { return Catch::getResultCapture().getCurrentTestName(); }

/// |measured - expected| <= tol (absolute).
inline void check_abs(const std::string& name, const std::string& quantity, double measured, double expected, double tol) {
  const bool pass = std::abs(measured - expected) <= tol;
  record(name, quantity, expected, measured, "abs " + num(tol), pass);
  INFO(name << ": " << quantity << " measured " << measured << ", expected " << expected << " +- " << tol);
  REQUIRE(pass);
}

/// |measured - expected| <= tol * |expected| (relative).
inline void check_rel(const std::string& name, const std::string& quantity, double measured, double expected, double tol) {
  const bool pass = std::abs(measured - expected) <= tol * std::abs(expected);
  record(name, quantity, expected, measured, "rel " + num(tol), pass);
  INFO(name << ": " << quantity << " measured " << measured << ", expected " << expected << " +- " << tol * 100 << " %");
  REQUIRE(pass);
}

/// measured < bound (a one-sided check).
inline void check_below(const std::string& name, const std::string& quantity, double measured, double bound) {
  const bool pass = measured < bound;
  record(name, quantity, bound, measured, "below", pass);
  INFO(name << ": " << quantity << " measured " << measured << ", expected < " << bound);
  REQUIRE(pass);
}

}  // namespace scree::test
