# I/O: files, sockets, kinematics, world, vision. Never CAF.
add_library(darwin_io STATIC
  trace/trace_sink.cpp
  trace/trace_convert.cpp)
target_include_directories(darwin_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(darwin_io PUBLIC nlohmann_json::nlohmann_json
                      Threads::Threads)
darwin_forbid_caf(darwin_io)
