# Benchmarks: built on request (-DDARWIN_BUILD_BENCH=ON, or
# `bash .ci/setup bench`), never part of the test suite.
find_package(benchmark REQUIRED)

add_executable(bench_trace bench_trace.cpp)
target_link_libraries(bench_trace PRIVATE darwin_actors benchmark::benchmark)

add_executable(bench_pmp bench_pmp.cpp)
target_link_libraries(bench_pmp PRIVATE darwin_io darwin_neural)
# KDL is a benchmark-only dependency (Debian: liborocos-kdl-dev). Debian
# builds it without AVX; Eigen objects cannot cross between code built with
# and without it, so KDL runs in its own process (bench_kdl, no darwin_arch)
# on the targets bench_pmp writes.
find_package(orocos_kdl QUIET)
find_package(urdfdom REQUIRED)
if(orocos_kdl_FOUND)
  add_executable(bench_kdl bench_kdl.cpp)
  target_include_directories(bench_kdl SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS}
                             ${urdfdom_INCLUDE_DIRS})
  target_link_libraries(bench_kdl PRIVATE ${orocos_kdl_LIBRARIES}
                        ${urdfdom_LIBRARIES} darwin_build)
  target_compile_definitions(bench_pmp PRIVATE
    DARWIN_BENCH_KDL="$<TARGET_FILE:bench_kdl>")
  add_dependencies(bench_pmp bench_kdl)
else()
  message(STATUS "KDL not found: bench_pmp runs without the KDL column")
endif()

add_executable(bench_memory bench_memory.cpp)
target_link_libraries(bench_memory PRIVATE darwin_neural)

add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE darwin_io)

add_executable(bench_insert bench_insert.cpp)
target_link_libraries(bench_insert PRIVATE darwin_actors)
target_compile_definitions(bench_insert PRIVATE DARWIN_EXE="$<TARGET_FILE:darwin>")
add_dependencies(bench_insert darwin)

add_executable(bench_fuzz bench_fuzz.cpp)
target_include_directories(bench_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_fuzz PRIVATE darwin_io)

add_executable(bench_learning bench_learning.cpp)
target_link_libraries(bench_learning PRIVATE darwin_actors opencv_imgproc
                      opencv_imgcodecs)

add_executable(bench_physics bench_physics.cpp)
target_include_directories(bench_physics PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_physics PRIVATE darwin_physics)

add_executable(bench_nodes bench_nodes.cpp)
target_link_libraries(bench_nodes PRIVATE darwin_actors)

# darwin's own build settings (the CPU level, warnings, sanitizers).
foreach(b bench_trace bench_pmp bench_memory bench_vision bench_insert
          bench_fuzz bench_learning bench_nodes bench_physics)
  target_link_libraries(${b} PRIVATE darwin_cpu)
endforeach()
