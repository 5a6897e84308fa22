// Catch2 entry point for all of Scree's C++ tests.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
