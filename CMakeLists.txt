# darwin: the DARWIN cognitive architecture as supervised CAF actors.
#
# Targets and the dependency rule (see README.md, Layout):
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
  # Whoever links the installed, sanitized libraries needs the runtime too.
  target_link_options(darwin_arch INTERFACE -fsanitize=${DARWIN_SANITIZERS})
  # GCC 12 reports false maybe-uninitialized warnings in <regex> and
  # <functional> under the sanitizers' instrumentation.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

# -- CAF: Debian ships no CMake config; cmake/darwin_caf.cmake wraps it in
# imported targets (and is installed, for find_package(darwin)).
include(${PROJECT_SOURCE_DIR}/cmake/darwin_caf.cmake)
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
         "#error \"neural/ and io/ must not include CAF (${_h}); see README.md, Layout\"\n")
  endif()
endforeach()
function(darwin_forbid_caf target)
  target_include_directories(${target} BEFORE PRIVATE "${DARWIN_NOCAF_DIR}")
endfunction()

# -- where things go on `cmake --install` (GNU layout under the prefix) ------
include(GNUInstallDirs)
set(DARWIN_INSTALL_CONFIG_DIR "${CMAKE_INSTALL_FULL_DATADIR}/darwin/config")
# darwin_public_headers(target): the repository root on the include path in
# the build tree ("neural/mlp/mlp.hpp"), include/darwin when installed.
function(darwin_public_headers target)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/darwin>)
endfunction()

add_subdirectory(messages)
add_subdirectory(neural)
add_subdirectory(io)
add_subdirectory(actors)

# -- the installable package: find_package(darwin) gives darwin::messages,
# darwin::neural, darwin::io, darwin::actors (docs/installing.md) ----------
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set_target_properties(darwin_arch PROPERTIES EXPORT_NAME arch)
set_target_properties(darwin_messages PROPERTIES EXPORT_NAME messages)
set_target_properties(darwin_neural PROPERTIES EXPORT_NAME neural)
set_target_properties(darwin_io PROPERTIES EXPORT_NAME io)
set_target_properties(darwin_pcl PROPERTIES EXPORT_NAME pcl
  INSTALL_RPATH "$ORIGIN")
set_target_properties(darwin_actors PROPERTIES EXPORT_NAME actors)
set_target_properties(darwin PROPERTIES
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS darwin_arch darwin_messages darwin_neural darwin_io darwin_pcl
                darwin_actors
        EXPORT darwin-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS darwin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir messages neural io actors)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/darwin/${dir}
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/darwin/config)
set(DARWIN_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/darwin)
install(EXPORT darwin-targets NAMESPACE darwin:: DESTINATION ${DARWIN_CMAKE_DIR})
include(CMakePackageConfigHelpers)
set(DARWIN_CONFIG_REL ${CMAKE_INSTALL_DATADIR}/darwin/config)
configure_package_config_file(cmake/darwin-config.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/darwin-config.cmake
  INSTALL_DESTINATION ${DARWIN_CMAKE_DIR} PATH_VARS DARWIN_CONFIG_REL)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/darwin-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/darwin-config.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/darwin-config-version.cmake
              cmake/darwin_caf.cmake
        DESTINATION ${DARWIN_CMAKE_DIR})

if(DARWIN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DARWIN_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
