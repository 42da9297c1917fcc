# darwin: the DARWIN cognitive architecture as supervised CAF actors.
#
# Targets and the dependency rule (see README, Layout):
#   darwin_messages  typed messages, CAF core + std only
#   darwin_neural    neural models, Eigen only (never CAF)
#   darwin_io        kinematics, world, vision, sockets, files (never CAF)
#   darwin_actors    one actor per module, supervisors, node launcher
#   darwin           the executable
cmake_minimum_required(VERSION 3.18)
# C is enabled as well: find_package(PCL) on Debian 12 needs MPI::MPI_C.
project(darwin VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(DARWIN_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DARWIN_WITH_OPENNI2 "RGB-D sensors and .oni recordings through OpenNI2 (libopenni2-dev)" OFF)
option(DARWIN_BUILD_BENCH "Build the Google Benchmark programs in tests/bench" OFF)
set(DARWIN_SANITIZERS "" CACHE STRING
    "Comma-separated sanitizers, e.g. address,undefined")

# -- toolchain helpers: ccache and lld when present --------------------------
find_program(DARWIN_CCACHE ccache)
if(DARWIN_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${DARWIN_CCACHE}")
  set(CMAKE_C_COMPILER_LAUNCHER "${DARWIN_CCACHE}")
endif()
find_program(DARWIN_LLD ld.lld)
if(DARWIN_LLD)
  add_link_options(-fuse-ld=lld)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# One instruction set for the whole build: Eigen's alignment depends on it,
# and translation units built for different ones corrupt each other's heap
# when they pass Eigen objects. AVX2 + FMA roughly double training speed.
# Every darwin target links darwin_arch; only code that must share Eigen
# objects with a library built without it (KDL in tests/bench) does not.
set(DARWIN_ARCH "x86-64-v3" CACHE STRING "-march= for darwin targets (empty: none)")
add_library(darwin_arch INTERFACE)
if(DARWIN_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(darwin_arch INTERFACE -march=${DARWIN_ARCH})
endif()
# Our inline functions (Eigen's among them) stay inside our binaries: a
# shared library such as PCL must never bind to our AVX copies of them.
target_compile_options(darwin_arch INTERFACE -fvisibility-inlines-hidden)
if(DARWIN_SANITIZERS)
  add_compile_options(-fsanitize=${DARWIN_SANITIZERS} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DARWIN_SANITIZERS})
  # GCC 12 reports false maybe-uninitialized warnings in <regex> and
  # <functional> under the sanitizers' instrumentation.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

# -- CAF: Debian ships no CMake config, so wrap it in imported targets -------
find_path(CAF_INCLUDE_DIR caf/all.hpp)
find_library(CAF_CORE_LIBRARY caf_core)
find_library(CAF_IO_LIBRARY caf_io)
find_library(CAF_OPENSSL_LIBRARY caf_openssl)
if(NOT CAF_INCLUDE_DIR OR NOT CAF_CORE_LIBRARY OR NOT CAF_IO_LIBRARY)
  message(FATAL_ERROR "CAF not found: install libcaf-dev (bash .ci/setup does)")
endif()
file(STRINGS "${CAF_INCLUDE_DIR}/caf/config.hpp" _caf_version_line
     REGEX "^#define CAF_VERSION [0-9]+")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" CAF_VERSION "${_caf_version_line}")
if(CAF_VERSION LESS 1706 OR NOT CAF_VERSION LESS 1800)
  message(FATAL_ERROR "darwin needs CAF 0.17.6+ (0.17 series), found ${CAF_VERSION}")
endif()
find_package(Threads REQUIRED)
add_library(CAF::core UNKNOWN IMPORTED)
set_target_properties(CAF::core PROPERTIES
  IMPORTED_LOCATION "${CAF_CORE_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${CAF_INCLUDE_DIR}"
  INTERFACE_LINK_LIBRARIES Threads::Threads)
add_library(CAF::io UNKNOWN IMPORTED)
set_target_properties(CAF::io PROPERTIES
  IMPORTED_LOCATION "${CAF_IO_LIBRARY}"
  INTERFACE_LINK_LIBRARIES CAF::core)
if(CAF_OPENSSL_LIBRARY)
  add_library(CAF::openssl UNKNOWN IMPORTED)
  set_target_properties(CAF::openssl PROPERTIES
    IMPORTED_LOCATION "${CAF_OPENSSL_LIBRARY}"
    INTERFACE_LINK_LIBRARIES CAF::io)
endif()
message(STATUS "CAF ${CAF_VERSION}: ${CAF_CORE_LIBRARY}")

# -- other dependencies -------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)

# -- the dependency rule, enforced --------------------------------------------
# CAF's headers sit in /usr/include, so "not linking CAF" alone would not stop
# an include. darwin_forbid_caf(target) puts a shadow tree first on the
# target's include path in which every caf/ header is an #error.
set(DARWIN_NOCAF_DIR "${CMAKE_BINARY_DIR}/nocaf")
file(GLOB_RECURSE _caf_headers RELATIVE "${CAF_INCLUDE_DIR}"
     "${CAF_INCLUDE_DIR}/caf/*")
foreach(_h IN LISTS _caf_headers)
  if(NOT EXISTS "${DARWIN_NOCAF_DIR}/${_h}")
    file(WRITE "${DARWIN_NOCAF_DIR}/${_h}"
         "#error \"neural/ and io/ must not include CAF (${_h}); see README, Layout\"\n")
  endif()
endforeach()
function(darwin_forbid_caf target)
  target_include_directories(${target} BEFORE PRIVATE "${DARWIN_NOCAF_DIR}")
endfunction()

add_subdirectory(messages)
add_subdirectory(neural)
add_subdirectory(io)
add_subdirectory(actors)

if(DARWIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DARWIN_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
