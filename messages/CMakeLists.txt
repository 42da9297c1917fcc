# Typed messages: CAF core and std only (no Eigen, OpenCV or PCL).
add_library(darwin_messages STATIC errc.cpp registry.cpp)
target_include_directories(darwin_messages PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(darwin_messages PUBLIC CAF::core darwin_arch)
