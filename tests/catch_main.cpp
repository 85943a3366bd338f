// The one translation unit that holds Catch2's main(); kept alone because it takes ~25 s to build.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
