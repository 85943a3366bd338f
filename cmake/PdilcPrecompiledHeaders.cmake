# Precompiled headers: Eigen's dense module and the standard library, which most translation
# units of the layers from plants up include, are parsed once per build instead of once per
# translation unit; the test executable has its own with Catch2 added.
#
# What goes in is measured (docs/performance.md, "Build time"): a precompiled header is loaded
# whole by every file that uses it, and with nlohmann/json or toml11 precompiled a file still
# spends ~1.4 s of the ~2.4 s they cost it (both emit code into every file that includes them),
# so they stay out, and so do the layers that do not use Eigen (base, io, geometry: their files
# compile in 1-2 s and would gain little).
#
# One precompiled header, held by the object library pdilc_pch, serves the layers, the `pdilc`
# executable, the examples and the benchmarks (pdilc_use_pch: REUSE_FROM). Third-party and
# standard headers only: a pdilc header in it would make a layer's header visible to the layers
# below it (a back-edge would compile, tests/package/layering_test.cpp) and would rebuild
# everything when it changed.
#
# Only with GCC, the compiler scripts/run builds with: GCC accepts one precompiled header across
# targets whose -D options differ in macros the header does not use (Ceres' and NLopt's defines,
# the tests' paths), clang rejects it, so the clang builds (scripts/run fuzz) parse the headers
# as before. -DPDILC_PCH=OFF (or CMAKE_DISABLE_PRECOMPILE_HEADERS) turns them off; the build is
# the same without them, only slower, and every file includes what it uses either way.
option(PDILC_PCH "Precompiled headers for the heavy third-party headers (GCC only)" ON)

set(PDILC_PCH_ENABLED OFF)
if(PDILC_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(PDILC_PCH_ENABLED ON)
endif()

set(PDILC_PCH_HEADERS
    <algorithm> <array> <cmath> <complex> <cstddef> <cstdint> <cstdio> <cstdlib> <functional>
    <iomanip> <limits> <memory> <optional> <sstream> <string> <utility> <vector> <Eigen/Dense>)

if(PDILC_PCH_ENABLED)
  # Compiled with the flags of every layer (the build type's, CMAKE_CXX_FLAGS, C++17): the
  # sanitized build's flags reach it exactly as they reach the sources that reuse it.
  # The object library needs a source of its own; the precompiled header is its real product.
  file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/pdilc_pch.cpp
       CONTENT "// The holder of the shared precompiled header (cmake/PdilcPrecompiledHeaders.cmake).\n")
  add_library(pdilc_pch OBJECT ${CMAKE_BINARY_DIR}/generated/pdilc_pch.cpp)
  target_compile_features(pdilc_pch PRIVATE cxx_std_17)
  target_link_libraries(pdilc_pch PRIVATE Eigen3::Eigen)
  target_precompile_headers(pdilc_pch PRIVATE ${PDILC_PCH_HEADERS})
endif()

# The shared precompiled header for `target` (a layer that links Eigen, the executable, an
# example, a benchmark).
function(pdilc_use_pch target)
  if(PDILC_PCH_ENABLED)
    target_precompile_headers(${target} REUSE_FROM pdilc_pch)
  endif()
endfunction()

# The test executable's own precompiled header: the shared one's headers and Catch2's.
function(pdilc_use_test_pch target)
  if(PDILC_PCH_ENABLED)
    target_precompile_headers(${target} PRIVATE ${PDILC_PCH_HEADERS} <catch2/catch.hpp>)
  endif()
endfunction()
