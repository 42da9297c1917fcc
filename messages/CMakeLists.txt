# Typed messages: CAF core and std only (no Eigen, OpenCV or PCL).
add_library(darwin_messages STATIC errc.cpp frame_codec.cpp registry.cpp)
darwin_public_headers(darwin_messages)
target_link_libraries(darwin_messages PUBLIC CAF::core)
darwin_target_settings(darwin_messages)
