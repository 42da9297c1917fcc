# darwin: the DARWIN cognitive architecture as supervised CAF actors.
#
# Targets and the dependency rule (see README.md, Layout):
#   darwin_messages  typed messages, CAF core + std only
#   darwin_neural    neural models, Eigen only (never CAF)
#   darwin_io        kinematics, world, vision, sockets, files (never CAF)
#   darwin_physics   the MuJoCo engine of the cell (never CAF)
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

# -- build settings -----------------------------------------------------------
# Two kinds, kept apart so that a consumer of the installed package gets
# only what it must share with darwin's libraries:
#   darwin_build  darwin's own targets, never exported: warnings, the CPU
#                 level, sanitizers, hidden inline functions
#   darwin_arch   exported (darwin::arch): Eigen's alignment, which every
#                 translation unit that passes Eigen objects to darwin's
#                 code must agree on (and a sanitized build's runtime)
# The CPU level: AVX2 + FMA (x86-64-v3) roughly double training speed; it
# is a property of darwin's binaries (-DDARWIN_ARCH= builds them portable).
# Eigen aligns heap blocks by EIGEN_MAX_ALIGN_BYTES and fixed-size objects
# by EIGEN_MAX_STATIC_ALIGN_BYTES, both 32 under AVX and 16 without: set
# both to 32 everywhere, code built without AVX (a consumer's) lays out
# darwin's Eigen members as darwin's libraries do (the install test's
# consumer crashed in an Isometry3d product with the first alone). Only code that shares Eigen objects with a library built with 16
# (KDL in tests/bench) links neither.
set(DARWIN_ARCH "x86-64-v3" CACHE STRING "-march= for darwin's own targets (empty: none)")
add_library(darwin_build INTERFACE)
target_compile_options(darwin_build INTERFACE -Wall -Wextra -Wpedantic)
add_library(darwin_arch INTERFACE)
target_compile_definitions(darwin_arch INTERFACE EIGEN_MAX_ALIGN_BYTES=32
                           EIGEN_MAX_STATIC_ALIGN_BYTES=32)
# darwin_cpu: darwin_build plus the CPU level (not for darwin_pcl, which
# stays at the SSE2 baseline).
add_library(darwin_cpu INTERFACE)
target_link_libraries(darwin_cpu INTERFACE darwin_build darwin_arch)
if(DARWIN_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(darwin_cpu INTERFACE -march=${DARWIN_ARCH})
endif()
# Our inline functions (Eigen's among them) stay inside our binaries: a
# shared library such as PCL must never bind to our AVX copies of them.
target_compile_options(darwin_cpu INTERFACE -fvisibility-inlines-hidden)
if(DARWIN_SANITIZERS)
  target_compile_options(darwin_build INTERFACE -fsanitize=${DARWIN_SANITIZERS}
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(darwin_build INTERFACE -fsanitize=${DARWIN_SANITIZERS})
  # Whoever links the installed, sanitized libraries needs the runtime too.
  target_link_options(darwin_arch INTERFACE -fsanitize=${DARWIN_SANITIZERS})
  # GCC 12 reports false maybe-uninitialized warnings in <regex> and
  # <functional> under the sanitizers' instrumentation.
  target_compile_options(darwin_build INTERFACE -Wno-maybe-uninitialized)
endif()
# darwin_target_settings(target): a darwin target's own build settings
# (private, never in the export) and the shared alignment (public).
function(darwin_target_settings target)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:darwin_cpu>)
  get_target_property(type ${target} TYPE)
  if(NOT type STREQUAL "EXECUTABLE")
    target_link_libraries(${target} PUBLIC darwin_arch)
  endif()
endfunction()

# -- CAF: Debian ships no CMake config; cmake/darwin_caf.cmake wraps it in
# imported targets (and is installed, for find_package(darwin)).
include(${PROJECT_SOURCE_DIR}/cmake/darwin_caf.cmake)
message(STATUS "CAF ${CAF_VERSION}: ${CAF_CORE_LIBRARY}")

# -- other dependencies -------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
# Boost.Asio (header-only) for the line servers and clients of io/rpc:
# linked by darwin_io only in the build tree (nothing of it is exported).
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
set_target_properties(darwin_physics PROPERTIES EXPORT_NAME physics)
set_target_properties(darwin_pcl PROPERTIES EXPORT_NAME pcl
  INSTALL_RPATH "$ORIGIN")
set_target_properties(darwin_actors PROPERTIES EXPORT_NAME actors)
set_target_properties(darwin PROPERTIES
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set_target_properties(darwin_tls_error_queue PROPERTIES
                      EXPORT_NAME tls_error_queue)
install(TARGETS darwin_arch darwin_messages darwin_neural darwin_io
                darwin_physics darwin_pcl
                darwin_actors darwin_tls_error_queue
        EXPORT darwin-targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS darwin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `cmake --install --strip` strips the executable and the shared library;
# the static libraries keep their symbols and lose their debug information
# too (docs/installing.md: the sizes).
install(CODE "
  if(CMAKE_INSTALL_DO_STRIP)
    foreach(lib messages neural io actors)
      execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug
        \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/libdarwin_\${lib}.a\")
    endforeach()
  endif()")
foreach(dir messages neural io actors)
  # The libraries' headers; not the internal ones (*_internal.hpp), nor
  # the executable's own (actors/cli: its command line and line editing).
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/darwin/${dir}
          FILES_MATCHING PATTERN "*.hpp"
          PATTERN "*_internal.hpp" EXCLUDE
          REGEX "/cli/(cli|line_input|train_progress)\\.hpp$" EXCLUDE)
endforeach()
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/darwin/config)
# The live view's page, and the parts of its npm libraries it loads (when
# .ci/setup installed them: at install time, not configure time).
install(DIRECTORY io/view/web/ DESTINATION ${CMAKE_INSTALL_DATADIR}/darwin/view
        PATTERN node_modules EXCLUDE PATTERN "package*.json" EXCLUDE)
install(CODE "
  foreach(d three/build three/examples/jsm/controls)
    set(src \"${PROJECT_SOURCE_DIR}/io/view/web/node_modules/\${d}\")
    if(EXISTS \"\${src}\")
      get_filename_component(parent \"\${d}\" DIRECTORY)
      file(INSTALL \"\${src}\" DESTINATION
        \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/darwin/view/node_modules/\${parent}\")
    endif()
  endforeach()")
install(FILES actors/tls_error_queue.cpp
        DESTINATION ${CMAKE_INSTALL_DATADIR}/darwin/src)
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
