# Neural models: Eigen only. Never include CAF here; the neural test target
# does not link CAF, so an include of it fails the build.
add_library(darwin_neural STATIC hubs/word_encoding.cpp)
target_include_directories(darwin_neural PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(darwin_neural PUBLIC Eigen3::Eigen)
darwin_forbid_caf(darwin_neural)
