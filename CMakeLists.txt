cmake_minimum_required(VERSION 3.18)
project(pdilc VERSION 0.1.0 LANGUAGES C CXX)

# Every dependency comes from a Debian 12 package, found through its CMake config.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PDILC_BUILD_TESTS "Build the Catch2 test suite" ON)
option(PDILC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PDILC_BUILD_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; scripts/run fuzz)" OFF)

find_package(Eigen3 3.3 REQUIRED CONFIG)
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(Ceres REQUIRED CONFIG)
find_package(NLopt REQUIRED CONFIG)
find_package(CLI11 REQUIRED CONFIG)
find_package(toml11 REQUIRED CONFIG)
find_package(nlohmann_json REQUIRED CONFIG)
find_package(Spectra REQUIRED CONFIG)
find_package(Threads REQUIRED)
# Optional: the tuner's evaluations on MPI ranks (OpenMPI, Debian's libopenmpi-dev; the C API),
# on by default where MPI is found; the libraries and the CLI build without it.
find_package(MPI COMPONENTS C QUIET)
option(PDILC_WITH_MPI "Build the MPI evaluation pool (mpirun -np K pdilc tune)" ${MPI_C_FOUND})
if(PDILC_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
endif()

# ---------------------------------------------------------------------------------------------
# The layers. Each is a static library whose headers are included as <pdilc/LAYER/name.hpp>.
# A layer sees the headers of the layers it links and of nothing else: its include directory is
# a one-entry tree build/include/LAYER/pdilc/LAYER -> the layer's folder, so including a header
# of a layer above (a back-edge) fails to compile, and a symbol of one fails to link.
# docs/architecture.md draws the same graph.
include(cmake/PdilcPrecompiledHeaders.cmake)
include(cmake/PdilcLayer.cmake)

pdilc_layer(base           src/pdilc/base     PUBLIC Threads::Threads)
pdilc_layer(io             src/pdilc/io       PUBLIC pdilc::base toml11::toml11 nlohmann_json::nlohmann_json)
pdilc_layer(plants         plants             PUBLIC pdilc::io Eigen3::Eigen)
pdilc_layer(sim            src/pdilc/sim      PUBLIC pdilc::plants PRIVATE SUNDIALS::cvode)
pdilc_layer(geometry       src/pdilc/geometry PUBLIC pdilc::io)
pdilc_layer(learning       src/pdilc/learning PUBLIC pdilc::sim pdilc::geometry)
pdilc_layer(analysis       src/pdilc/analysis PUBLIC pdilc::learning PRIVATE Spectra::Spectra)
pdilc_layer(report         src/pdilc/report   PUBLIC pdilc::analysis)
pdilc_layer(identification identification     PUBLIC pdilc::sim PRIVATE Ceres::ceres)
pdilc_layer(tuning         tuning             PUBLIC pdilc::analysis PRIVATE NLopt::nlopt)
pdilc_layer(export         export             PUBLIC pdilc::tuning)
pdilc_layer(compare        compare            PUBLIC pdilc::tuning)
if(PDILC_WITH_MPI)
  pdilc_layer(mpi          mpi                PUBLIC pdilc::tuning PRIVATE MPI::MPI_C)
  pdilc_use_pch(pdilc_mpi)
  # Quiet and optional in the installed configuration: only a consumer of pdilc::mpi needs MPI
  # (its C library: FindMPI's C component needs a project with the C language enabled).
  set(PDILC_FIND_MPI "find_package(MPI QUIET COMPONENTS C)")
endif()
# The layers that link Eigen compile with the shared precompiled header
# (cmake/PdilcPrecompiledHeaders.cmake).
foreach(layer plants sim learning analysis report identification tuning export compare)
  pdilc_use_pch(pdilc_${layer})
endforeach()

# The paper's stage is compiled in from the very TOML file users copy (plants/paper_stage.toml).
file(READ ${CMAKE_SOURCE_DIR}/plants/paper_stage.toml PDILC_PAPER_STAGE_TOML)
configure_file(${CMAKE_SOURCE_DIR}/plants/builtin_stage.cpp.in
               ${CMAKE_BINARY_DIR}/generated/builtin_stage.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plants/paper_stage.toml)
target_sources(pdilc_plants PRIVATE ${CMAKE_BINARY_DIR}/generated/builtin_stage.cpp)
configure_file(${CMAKE_SOURCE_DIR}/src/pdilc/base/version.cpp.in
               ${CMAKE_BINARY_DIR}/generated/version.cpp @ONLY)
target_sources(pdilc_base PRIVATE ${CMAKE_BINARY_DIR}/generated/version.cpp)

# Everything: what the application, the tests and an embedding program link, with the umbrella
# header <pdilc/pdilc.hpp> (src/pdilc/pdilc.hpp) for the common path.
add_library(pdilc_all INTERFACE)
target_link_libraries(pdilc_all INTERFACE pdilc::report pdilc::identification pdilc::tuning
                                          pdilc::export pdilc::compare)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/include/all/pdilc)
if(NOT EXISTS ${CMAKE_BINARY_DIR}/include/all/pdilc/pdilc.hpp)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/src/pdilc/pdilc.hpp
       ${CMAKE_BINARY_DIR}/include/all/pdilc/pdilc.hpp SYMBOLIC)
endif()
target_include_directories(pdilc_all INTERFACE $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/include/all>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(pdilc_all PROPERTIES EXPORT_NAME pdilc)
add_library(pdilc::pdilc ALIAS pdilc_all)

# The application: the `pdilc` executable and its subcommands (the demo among them).
file(GLOB PDILC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(pdilc ${PDILC_CLI_SOURCES})
target_compile_options(pdilc PRIVATE -Wall -Wextra)
target_link_libraries(pdilc PRIVATE pdilc::pdilc CLI11::CLI11)
pdilc_use_pch(pdilc)
if(PDILC_WITH_MPI)
  target_link_libraries(pdilc PRIVATE pdilc::mpi)
  target_compile_definitions(pdilc PRIVATE PDILC_WITH_MPI)
endif()
# Every subcommand's file includes CLI11, which compiles ~7 s of its own code into each file that
# includes it (its validators and their std::function objects, at -O3): compiled in batches of
# 8 files, the executable builds it twice instead of ten times (docs/performance.md).
set_target_properties(pdilc PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)

# ---------------------------------------------------------------------------------------------
# Installation: `cmake --install build [--prefix P]` puts the libraries, headers, the `pdilc`
# executable, the bundled stage and logs (share/pdilc) and the package configuration that makes
# find_package(pdilc) work; `cpack -G DEB` (in the build directory) makes a Debian package of it.
install(TARGETS pdilc_all EXPORT pdilcTargets)
install(FILES ${CMAKE_SOURCE_DIR}/src/pdilc/pdilc.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pdilc)
install(TARGETS pdilc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_SOURCE_DIR}/plants/paper_stage.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/pdilc)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/plants/logs DESTINATION ${CMAKE_INSTALL_DATADIR}/pdilc)
install(EXPORT pdilcTargets NAMESPACE pdilc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdilc)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/pdilcConfig.cmake.in
  ${CMAKE_BINARY_DIR}/pdilcConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdilc)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/pdilcConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/pdilcConfig.cmake ${CMAKE_BINARY_DIR}/pdilcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/pdilc)

# The Debian package: its dependencies are the Debian 12 packages the README lists (the -dev
# packages, because the installed headers and CMake configuration need them to embed pdilc).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME pdilc)
set(CPACK_PACKAGE_VENDOR "pdilc")
set(CPACK_PACKAGE_CONTACT "pdilc maintainers <pdilc@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "PID + iterative learning control for multi-axis precision stages (TDILC, PDILC)")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "libeigen3-dev, libsundials-dev, libceres-dev, libnlopt-cxx-dev, libtoml11-dev, nlohmann-json3-dev, libspectra-dev, gnuplot-nox")
if(PDILC_WITH_MPI)  # pdilc::mpi's installed configuration finds MPI
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", libopenmpi-dev")
endif()
include(CPack)

if(PDILC_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 2.13 REQUIRED CONFIG)
  include(Catch)
  # The CATCH_CONFIG_MAIN translation unit takes ~25 s to compile: it lives alone in its own
  # library so that editing a test never rebuilds it.
  add_library(pdilc_catch_main STATIC tests/catch_main.cpp)
  target_link_libraries(pdilc_catch_main PUBLIC Catch2::Catch2)
  file(GLOB_RECURSE PDILC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp)
  # The MPI component's tests (tests/mpi) are their own executable, built where it is.
  list(FILTER PDILC_TEST_SOURCES EXCLUDE REGEX "/tests/mpi/")
  add_executable(pdilc_tests ${PDILC_TEST_SOURCES})
  target_compile_options(pdilc_tests PRIVATE -Wall -Wextra)
  target_include_directories(pdilc_tests PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(pdilc_tests PRIVATE pdilc::pdilc pdilc_catch_main)
  pdilc_use_test_pch(pdilc_tests)
  target_compile_definitions(pdilc_tests PRIVATE
    PDILC_CLI_PATH="$<TARGET_FILE:pdilc>" PDILC_BINARY_DIR="${CMAKE_BINARY_DIR}"
    PDILC_PROJECT_VERSION="${PROJECT_VERSION}" PDILC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(pdilc_tests pdilc)
  catch_discover_tests(pdilc_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  if(PDILC_WITH_MPI)
    file(GLOB PDILC_MPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/mpi/*_test.cpp)
    add_executable(pdilc_mpi_tests ${PDILC_MPI_TEST_SOURCES})
    target_compile_options(pdilc_mpi_tests PRIVATE -Wall -Wextra)
    target_include_directories(pdilc_mpi_tests PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_libraries(pdilc_mpi_tests PRIVATE pdilc::pdilc pdilc::mpi pdilc_catch_main)
    target_compile_definitions(pdilc_mpi_tests PRIVATE
      PDILC_CLI_PATH="$<TARGET_FILE:pdilc>" PDILC_BINARY_DIR="${CMAKE_BINARY_DIR}"
      PDILC_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    add_dependencies(pdilc_mpi_tests pdilc)
    catch_discover_tests(pdilc_mpi_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  endif()
endif()

# Examples are built with everything else; the tests run them.
file(GLOB PDILC_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.cpp)
foreach(example ${PDILC_EXAMPLES})
  get_filename_component(name ${example} NAME_WE)
  add_executable(example_${name} ${example})
  target_compile_options(example_${name} PRIVATE -Wall -Wextra)
  target_link_libraries(example_${name} PRIVATE pdilc::pdilc)
  pdilc_use_pch(example_${name})
  if(PDILC_BUILD_TESTS)
    add_dependencies(pdilc_tests example_${name})
  endif()
endforeach()

if(PDILC_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
  file(GLOB PDILC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  foreach(bench ${PDILC_BENCH_SOURCES})
    get_filename_component(name ${bench} NAME_WE)
    add_executable(${name} ${bench})
    target_compile_options(${name} PRIVATE -Wall -Wextra)
    target_link_libraries(${name} PRIVATE pdilc::pdilc benchmark::benchmark)
    pdilc_use_pch(${name})
  endforeach()
endif()

if(PDILC_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
