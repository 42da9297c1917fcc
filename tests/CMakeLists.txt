# Catch2 v2 tests, discovered by ctest. Each layer has its own executable
# that links only what that layer may use: test_neural and test_io do not
# link CAF and include the shadow headers that turn any CAF include into an
# error.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(darwin_catch_main OBJECT catch_main.cpp)
target_link_libraries(darwin_catch_main PUBLIC Catch2::Catch2 darwin_cpu)

function(darwin_test name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:darwin_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 darwin_cpu)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}
                             ${CMAKE_CURRENT_SOURCE_DIR})
  # --warn NoTests: an entry whose name matches no test case fails instead
  # of passing with nothing run (a ';' in a name splits it in two). The
  # timeout only guards against a hang: every test is bounded by
  # iterations; the console fuzz's 10 000 lines (about 10 s) take over
  # 120 s under AddressSanitizer.
  catch_discover_tests(${name} EXTRA_ARGS --warn NoTests
                       PROPERTIES TIMEOUT 300)
endfunction()

darwin_test(test_neural neural/word_encoding_test.cpp neural/mlp_test.cpp
            neural/pmp_test.cpp neural/memory_test.cpp
            neural/planner_test.cpp neural/due_queue_test.cpp)
target_link_libraries(test_neural PRIVATE darwin_neural)
darwin_forbid_caf(test_neural)

# The recall has AVX2 paths and portable ones (the same sums in the same
# order): this target builds the memory and its tests without -march, so the
# portable paths are run too.
set(DARWIN_MEMORY_SOURCES episodic_memory recall recall_kernels sheet synthetic
  schemas)
list(TRANSFORM DARWIN_MEMORY_SOURCES
  REPLACE "(.+)" "${PROJECT_SOURCE_DIR}/neural/memory/\\1.cpp")
add_executable(test_memory_portable neural/memory_test.cpp
  ${DARWIN_MEMORY_SOURCES} $<TARGET_OBJECTS:darwin_catch_main>)
target_link_libraries(test_memory_portable PRIVATE Catch2::Catch2
                      Eigen3::Eigen darwin_build)
target_include_directories(test_memory_portable PRIVATE ${PROJECT_SOURCE_DIR}
                           ${CMAKE_CURRENT_SOURCE_DIR})
darwin_forbid_caf(test_memory_portable)
catch_discover_tests(test_memory_portable TEST_PREFIX "portable: "
                     EXTRA_ARGS --warn NoTests
                     PROPERTIES TIMEOUT 120)

darwin_test(test_io io/trace_test.cpp io/kinematics_test.cpp
            io/body_schema_test.cpp io/rpc_test.cpp io/memory_store_test.cpp
            io/hubs_test.cpp io/world_test.cpp io/render_test.cpp
            io/detect_test.cpp io/calibrate_test.cpp io/posture_test.cpp
            io/openni_test.cpp io/align_test.cpp io/controller_test.cpp
            io/fuzz_test.cpp io/numbers_test.cpp io/backends_test.cpp
            io/observer_test.cpp io/synergy_test.cpp io/learning_test.cpp
            io/teaching_test.cpp io/child_process_test.cpp
            io/view_server_test.cpp io/frame_pack_test.cpp)
target_compile_definitions(test_io PRIVATE
  DARWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(test_io PRIVATE darwin_io Boost::headers)
darwin_forbid_caf(test_io)

# The physics cell alone (it loads MuJoCo, OSMesa and LLVM).
darwin_test(test_physics io/physics_test.cpp)
target_link_libraries(test_physics PRIVATE darwin_physics)
darwin_forbid_caf(test_physics)

darwin_test(test_messages messages/roundtrip_test.cpp messages/errc_test.cpp)
target_link_libraries(test_messages PRIVATE darwin_messages)

darwin_test(test_actors actors/supervision_test.cpp actors/config_test.cpp
            actors/pmp_actor_test.cpp actors/memory_actor_test.cpp
            actors/perception_test.cpp actors/robot_io_test.cpp
            actors/acting_test.cpp actors/console_fuzz_test.cpp
            actors/console_text_test.cpp actors/observer_actor_test.cpp
            actors/plan_messages_test.cpp
            actors/stories_test.cpp actors/console_actor_test.cpp
            actors/any_robot_test.cpp actors/directory_test.cpp
            actors/detached_test.cpp actors/physics_story_test.cpp
            actors/view_test.cpp)
target_link_libraries(test_actors PRIVATE darwin_actors Boost::headers)
target_compile_definitions(test_actors PRIVATE
  DARWIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Real processes: a controller-sim and a node talking over a socket (the
# node grasps and inserts over TCP, then sees the controller go).
add_test(NAME controller_sim_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/controller_process_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(controller_sim_process PROPERTIES TIMEOUT 120)

# The package: cmake --install into a temporary prefix, then a consumer
# project built against it (tests/install/consumer).
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
                 ${CMAKE_BINARY_DIR})
set_tests_properties(install_consumer PROPERTIES TIMEOUT 300)

# Every link, path and section named in docs and comments is there.
add_test(NAME references_resolve
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/references_test.sh
                 ${PROJECT_SOURCE_DIR})

# The command line: help on every subcommand, exit codes, flag errors.
add_test(NAME cli_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/cli_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(cli_process PROPERTIES TIMEOUT 120)

# Every example, in its quick mode, writing only under the build directory.
add_test(NAME examples_run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/examples_test.sh
                 ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(examples_run PROPERTIES TIMEOUT 900)

# Every Mermaid diagram darwin writes and ships, parsed by mermaid itself
# (tests/web: npm packages that .ci/setup installs).
add_test(NAME mermaid_parses_diagrams
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/mermaid_test.sh
                 $<TARGET_FILE:darwin> ${PROJECT_SOURCE_DIR})
set_tests_properties(mermaid_parses_diagrams PROPERTIES TIMEOUT 180)

# The live view's page in headless Chromium (tests/web/view_page.mjs),
# driving asm comf from the page of a running node.
add_test(NAME view_browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/view_browser_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(view_browser PROPERTIES TIMEOUT 300)

# Supervision in a real node process (darwin.debug.faults).
add_test(NAME escalation_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/escalation_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(escalation_process PROPERTIES TIMEOUT 120)

# kill -9 of a node process while its memory stores episodes.
add_executable(memory_writer processes/memory_writer.cpp)
target_link_libraries(memory_writer PRIVATE darwin_actors darwin_cpu)
add_test(NAME memory_kill_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/memory_kill_test.sh
                 $<TARGET_FILE:memory_writer> $<TARGET_FILE:darwin>)
set_tests_properties(memory_kill_process PROPERTIES TIMEOUT 300)

# The remote console between real processes (darwin console --connect).
add_test(NAME console_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/console_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(console_process PROPERTIES TIMEOUT 300)

# Manual 7.5 after the node's process restarted (what 7.4 stored, on disk).
add_test(NAME learning_restart_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/learning_restart_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(learning_restart_process PROPERTIES TIMEOUT 300)

# The three-node deployment as real processes on loopback (darwin launch):
# the same outcome as one node, a fault test per node, and a store retried
# after its memory node died (docs/distribution.md).
foreach(mode same action perception cognition stop store)
  add_test(NAME nodes_${mode}_process
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/nodes_test.sh
                   $<TARGET_FILE:darwin> ${mode})
  set_tests_properties(nodes_${mode}_process PROPERTIES TIMEOUT 300)
endforeach()

# TLS between nodes: darwin certs, a goal over TLS, the refusals.
add_test(NAME tls_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/tls_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(tls_process PROPERTIES TIMEOUT 300)

# A refused peer stays refused, and is retried slowly (two real nodes).
add_test(NAME refusal_process
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/processes/refusal_test.sh
                 $<TARGET_FILE:darwin>)
set_tests_properties(refusal_process PROPERTIES TIMEOUT 120)
