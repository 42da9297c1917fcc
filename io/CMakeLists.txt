# I/O: files, sockets, kinematics, world, vision. Never CAF.
find_package(urdfdom REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

add_library(darwin_io STATIC
  files/atomic_file.cpp
  memory/memory_store.cpp
  memory/memory_plot.cpp
  hubs/vocabulary_file.cpp
  hubs/hub_maps.cpp
  robot/body_schema.cpp
  robot/error_plot.cpp
  robot/kinematics.cpp
  robot/controller.cpp
  robot/posture.cpp
  robot/robot_config.cpp
  rpc/line_server.cpp
  world/world.cpp
  vision/camera.cpp
  vision/render.cpp
  vision/detect.cpp
  vision/pose_error.cpp
  vision/calibrate.cpp
  rpc/pmp_text.cpp
  trace/trace_sink.cpp
  trace/trace_convert.cpp)
target_include_directories(darwin_io PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(darwin_io SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(darwin_io
  PUBLIC darwin_neural Eigen3::Eigen nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE ${urdfdom_LIBRARIES} opencv_imgproc opencv_imgcodecs opencv_calib3d)
# Frames (io/vision/render.hpp) are cv::Mat: OpenCV's core is public.
target_link_libraries(darwin_io PUBLIC opencv_core)
target_include_directories(darwin_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(darwin_io PUBLIC
  DARWIN_DEFAULT_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
darwin_forbid_caf(darwin_io)
