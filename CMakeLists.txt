cmake_minimum_required(VERSION 3.25)
project(Vantage VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VANTAGE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(VANTAGE_BUILD_BENCH "Build the benchmarks in bench/" OFF)
option(VANTAGE_FUZZ "Build the libFuzzer targets of fuzz/ with ASan and UBSan (clang; scripts/fuzz.sh)" OFF)
set(VANTAGE_SANITIZE "" CACHE STRING
    "Sanitizers for the whole build with gcc: address,undefined or thread (scripts/test.sh --sanitize)")
set(VANTAGE_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the shared reference data (TSPLIB, registration scans, ...)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(cmake/VantageModule.cmake)

# The fuzz build (scripts/fuzz.sh): every target instrumented for libFuzzer's coverage,
# ASan and UBSan (undefined behaviour aborts, so libFuzzer reports it as a crash).
if(VANTAGE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VANTAGE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The sanitizer builds (scripts/test.sh --sanitize, issue 17): every target of the
# project instrumented; the system libraries are not (their suppressions, with reasons,
# are in test/sanitizers/). UBSan keeps going after a report unless UBSAN_OPTIONS says
# halt_on_error=1, which scripts/test.sh sets.
if(VANTAGE_SANITIZE AND NOT VANTAGE_FUZZ)
  add_compile_options(-fsanitize=${VANTAGE_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${VANTAGE_SANITIZE})
endif()

# Warnings for every target of the project, through one INTERFACE target.
add_library(vantage_warnings INTERFACE)
target_compile_options(vantage_warnings INTERFACE -Wall -Wextra)
install(TARGETS vantage_warnings EXPORT VantageTargets)

find_package(TBB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# MPI for `mpirun -np N vantage batch` (issue 16, jobs/src/batch); without it the batch runs
# in one process and everything else builds the same.
find_package(MPI COMPONENTS CXX QUIET)
set(VANTAGE_WITH_MPI ${MPI_CXX_FOUND})
# ROS 1 for the real-robot bridge (issue 18, ros/): built when Debian's ROS packages are
# found (cmake/VantageRos.cmake); without them everything else builds the same.
option(VANTAGE_WITH_ROS "Build the ROS 1 bridge (ros/) when Debian's ROS 1 packages are found" ON)
if(VANTAGE_WITH_ROS)
  include(cmake/VantageRos.cmake)
endif()

# Module libraries, in the dependency order of DESIGN.md.
add_subdirectory(engine)
add_subdirectory(storage)
add_subdirectory(registration)
add_subdirectory(mapping)
add_subdirectory(planning)
add_subdirectory(localization)
add_subdirectory(hw)
if(VANTAGE_WITH_ROS)
  add_subdirectory(ros)
endif()
add_subdirectory(jobs)
add_subdirectory(cli)

if(VANTAGE_FUZZ)
  add_subdirectory(fuzz)
elseif(VANTAGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
  add_subdirectory(fuzz)  # the replay drivers of the fuzz corpora and regressions
endif()
if(VANTAGE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# find_package(Vantage) support for other CMake projects.
include(CMakePackageConfigHelpers)
set(VANTAGE_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/Vantage")
install(EXPORT VantageTargets NAMESPACE vantage:: DESTINATION "${VANTAGE_CMAKE_DIR}")
configure_package_config_file(cmake/VantageConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/VantageConfig.cmake" INSTALL_DESTINATION "${VANTAGE_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/VantageConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/VantageConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/VantageConfigVersion.cmake" DESTINATION "${VANTAGE_CMAKE_DIR}")
