# Actors: one per module, thin handlers over neural/ and io/, supervisors
# and the node launcher. CAF translation units are slow (10-35 s each):
# keep them few.
add_library(darwin_actors STATIC
  traced.cpp
  node.cpp
  hubs.cpp
  pmp.cpp
  memory_cli.cpp
  memory.cpp
  perception.cpp
  acting.cpp)
target_include_directories(darwin_actors PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(darwin_actors PUBLIC darwin_messages darwin_neural
                      darwin_io CAF::core CAF::io)

add_executable(darwin main.cpp body_schema_cli.cpp world_cli.cpp)
target_link_libraries(darwin PRIVATE darwin_actors)
