# Actors: one per module, thin handlers over neural/ and io/, supervisors
# and the node launcher. CAF translation units are slow (10-35 s each):
# keep them few.
add_library(darwin_actors STATIC
  traced.cpp
  node.cpp
  directory.cpp
  directory_peers.cpp
  deployment.cpp
  node_config.cpp
  config_file.cpp
  option_table.cpp
  services.cpp
  hubs.cpp
  pmp.cpp
  memory.cpp
  cell_messages.cpp
  world.cpp
  vision.cpp
  opc.cpp
  robot_io.cpp
  grasp.cpp
  align.cpp
  align_loop.cpp
  observer.cpp
  observer_learning.cpp
  observer_messages.cpp
  observer_look.cpp
  observer_stop.cpp
  plan_messages.cpp
  view.cpp
  view_parts.cpp
  view_goal.cpp
  view_scene.cpp
  view_schemas.cpp
  cli/console.cpp
  cli/console_words.cpp
  cli/console_goal.cpp
  cli/console_teach.cpp
  cli/console_commands.cpp
  cli/console_text.cpp
  cli/remote_console.cpp)
# The live view's page: the sources' io/view/web, else the installed one.
set_source_files_properties(view_parts.cpp PROPERTIES COMPILE_DEFINITIONS
  "DARWIN_SOURCE_VIEW_DIR=\"${PROJECT_SOURCE_DIR}/io/view/web\";DARWIN_INSTALL_VIEW_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/darwin/view\"")
darwin_public_headers(darwin_actors)
darwin_target_settings(darwin_actors)
target_link_libraries(darwin_actors PUBLIC darwin_messages darwin_neural
                      darwin_io darwin_physics CAF::core CAF::io CAF::openssl)

# The command line (actors/cli/): one CLI11 application, a file per
# subcommand; only run.cpp sees CAF (the console, in darwin_actors, is
# fuzzed by the tests).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp)
if(NOT CLI11_INCLUDE_DIR)
  message(FATAL_ERROR "CLI11 not found: install libcli11-dev (bash .ci/setup does)")
endif()
add_executable(darwin
  cli/main.cpp
  cli/run.cpp
  cli/launch.cpp
  cli/launch_setup.cpp
  cli/certs.cpp
  cli/rpc.cpp
  cli/console_client.cpp
  cli/line_input.cpp
  cli/trace.cpp
  cli/body_schema.cpp
  cli/body_schema_training.cpp
  cli/train_progress.cpp
  cli/synergy.cpp
  cli/pmp_evaluate.cpp
  cli/robot_init.cpp
  cli/memory.cpp
  cli/world.cpp
  cli/calibrate.cpp
  cli/controller_sim.cpp
  cli/options.cpp
  cli/view.cpp)
darwin_target_settings(darwin)
target_include_directories(darwin SYSTEM PRIVATE ${CLI11_INCLUDE_DIR})
target_compile_definitions(darwin PRIVATE DARWIN_VERSION="${PROJECT_VERSION}")
# Line editing and history at the console's prompt (libedit-dev).
find_path(EDITLINE_INCLUDE_DIR editline/readline.h)
find_library(EDITLINE_LIBRARY edit)
if(NOT EDITLINE_INCLUDE_DIR OR NOT EDITLINE_LIBRARY)
  message(FATAL_ERROR "libedit not found: install libedit-dev (bash .ci/setup does)")
endif()
target_include_directories(darwin SYSTEM PRIVATE ${EDITLINE_INCLUDE_DIR})
target_link_libraries(darwin PRIVATE darwin_actors ${EDITLINE_LIBRARY})
# tls_error_queue.cpp wraps OpenSSL's TLS I/O calls for CAF's sessions. It
# must be compiled into the executable (a definition there comes before
# libssl's for libcaf_openssl): darwin::tls_error_queue carries the source
# to every executable that links it, this one and any consumer's that uses
# TLS links between nodes (docs/installing.md).
find_package(OpenSSL REQUIRED)
add_library(darwin_tls_error_queue INTERFACE)
target_sources(darwin_tls_error_queue INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/tls_error_queue.cpp>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_DATADIR}/darwin/src/tls_error_queue.cpp>)
target_link_libraries(darwin_tls_error_queue INTERFACE OpenSSL::SSL
                      ${CMAKE_DL_LIBS})
target_link_options(darwin_tls_error_queue INTERFACE
  "LINKER:--export-dynamic-symbol=SSL_read"
  "LINKER:--export-dynamic-symbol=SSL_write"
  "LINKER:--export-dynamic-symbol=SSL_connect"
  "LINKER:--export-dynamic-symbol=SSL_accept")
target_link_libraries(darwin PRIVATE darwin_tls_error_queue)
