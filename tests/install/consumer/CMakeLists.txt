# A project of someone else's: it finds an installed darwin and uses its
# body schema (darwin::io) and networks (darwin::neural). Built and run
# against `cmake --install` output by tests/install/install_test.sh.
cmake_minimum_required(VERSION 3.18)
project(darwin_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(darwin 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE darwin::io darwin::neural)

# With TLS links between nodes: the one line that brings darwin's OpenSSL
# error-queue wrappers into the executable.
add_executable(tls_consumer tls_consumer.cpp)
target_link_libraries(tls_consumer PRIVATE darwin::tls_error_queue)
