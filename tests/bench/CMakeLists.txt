# Benchmarks: built on request (-DDARWIN_BUILD_BENCH=ON, or
# `bash .ci/setup bench`), never part of the test suite.
find_package(benchmark REQUIRED)

add_executable(bench_trace bench_trace.cpp)
target_link_libraries(bench_trace PRIVATE darwin_actors benchmark::benchmark)
