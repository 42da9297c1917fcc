# Neural models: Eigen only. Never include CAF here: darwin_forbid_caf makes
# any CAF include an error, and the neural test target does not link CAF.
find_package(OpenMP)

add_library(darwin_neural STATIC
  hubs/word_encoding.cpp
  hubs/som.cpp
  hubs/hubs.cpp
  mlp/mlp.cpp
  mlp/train.cpp
  memory/episodic_memory.cpp
  memory/recall.cpp
  memory/recall_kernels.cpp
  memory/sheet.cpp
  memory/synthetic.cpp
  memory/planner.cpp
  memory/schemas.cpp
  pmp/pmp.cpp)
darwin_public_headers(darwin_neural)
target_link_libraries(darwin_neural PUBLIC Eigen3::Eigen)
darwin_target_settings(darwin_neural)
# Training runs Eigen's matrix products on both cores.
if(OpenMP_CXX_FOUND)
  target_link_libraries(darwin_neural PUBLIC OpenMP::OpenMP_CXX)
endif()
# Training and the PMP loop are hot even in RelWithDebInfo builds.
set_source_files_properties(mlp/train.cpp mlp/mlp.cpp pmp/pmp.cpp
  memory/episodic_memory.cpp memory/recall.cpp memory/planner.cpp PROPERTIES
  COMPILE_OPTIONS "-O3")
darwin_forbid_caf(darwin_neural)
