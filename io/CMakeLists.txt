# I/O: files, sockets, kinematics, world, vision. Never CAF.
find_package(urdfdom REQUIRED)
# spdlog: only io/log/log.cpp includes it (io/log/log.hpp is the facade).
find_package(spdlog REQUIRED)
# Certificates of the TLS links between nodes (io/net/tls.cpp; libssl-dev).
find_package(OpenSSL REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
# RGB-D frames packed for the links between nodes (io/vision/frame_pack.cpp).
find_package(zstd REQUIRED)
# PCL: only io/vision/pcl_core.cpp includes it (one slow translation unit).
find_package(PCL 1.13 REQUIRED
             COMPONENTS common search kdtree octree sample_consensus
                        segmentation)

add_library(darwin_io STATIC
  files/atomic_file.cpp
  files/token.cpp
  log/log.cpp
  text/numbers.cpp
  text/words.cpp
  text/base64.cpp
  memory/memory_store.cpp
  memory/memory_plot.cpp
  hubs/vocabulary_file.cpp
  hubs/hub_maps.cpp
  observer/goal.cpp
  observer/strokes.cpp
  observer/experience.cpp
  observer/teaching.cpp
  robot/body_schema.cpp
  robot/error_plot.cpp
  robot/reach_evaluation.cpp
  robot/robot_init.cpp
  robot/kinematics.cpp
  robot/servo.cpp
  robot/controller_session.cpp
  robot/controller_client.cpp
  robot/sim_robot.cpp
  robot/controller_robot.cpp
  robot/align.cpp
  robot/grasp_plan.cpp
  robot/posture.cpp
  robot/robot_config.cpp
  robot/synergy.cpp
  rpc/line_server.cpp
  rpc/line_client.cpp
  rpc/stream_server.cpp
  world/cell.cpp
  world/world.cpp
  vision/camera.cpp
  vision/render.cpp
  vision/detect.cpp
  vision/held_part.cpp
  vision/pose_error.cpp
  vision/calibrate.cpp
  vision/openni.cpp
  vision/frame_source.cpp
  vision/sim_camera.cpp
  vision/match_objects.cpp
  vision/recorded_frames.cpp
  vision/controller_camera.cpp
  vision/frame_pack.cpp
  rpc/pmp_text.cpp
  trace/trace_sink.cpp
  trace/trace_convert.cpp
  view/foxglove_server.cpp
  view/view_log.cpp
  net/tls.cpp
  net/endpoint.cpp
  process/child_process.cpp)
darwin_public_headers(darwin_io)
darwin_target_settings(darwin_io)
target_include_directories(darwin_io SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(darwin_io
  PUBLIC darwin_neural Eigen3::Eigen nlohmann_json::nlohmann_json
         Threads::Threads
  PRIVATE ${urdfdom_LIBRARIES} spdlog::spdlog opencv_imgproc opencv_imgcodecs opencv_calib3d
          OpenSSL::Crypto zstd::libzstd_shared $<BUILD_INTERFACE:Boost::headers>)
# Frames (io/vision/render.hpp) are cv::Mat: OpenCV's core is public.
target_link_libraries(darwin_io PUBLIC opencv_core)
target_include_directories(darwin_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# Where config/ is looked for after $DARWIN_CONFIG_DIR (io/robot/robot_config.hpp).
set_source_files_properties(robot/robot_config.cpp PROPERTIES COMPILE_DEFINITIONS
  "DARWIN_SOURCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/config\";DARWIN_INSTALL_CONFIG_DIR=\"${DARWIN_INSTALL_CONFIG_DIR}\"")
# PCL, behind its own shared library (io/vision/pcl_core.hpp says why):
# SSE2 baseline (no darwin_arch), hidden symbols, nothing Eigen across.
# Only PCL's own headers, not the VTK/Qt paths its imported targets carry
# (nor -isystem /usr/include, which breaks libstdc++'s #include_next).
set(darwin_pcl_includes "")
foreach(dir ${PCL_INCLUDE_DIRS})
  if(dir MATCHES "pcl")
    list(APPEND darwin_pcl_includes ${dir})
  endif()
endforeach()
add_library(darwin_pcl SHARED vision/pcl_core.cpp)
target_include_directories(darwin_pcl PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(darwin_pcl SYSTEM PRIVATE ${darwin_pcl_includes})
target_link_libraries(darwin_pcl PRIVATE Eigen3::Eigen
                      $<BUILD_INTERFACE:darwin_build>)
set_target_properties(darwin_pcl PROPERTIES CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)
foreach(lib pcl_common pcl_search pcl_kdtree pcl_octree pcl_sample_consensus
            pcl_segmentation)
  target_link_libraries(darwin_pcl PRIVATE $<TARGET_FILE:${lib}>)
endforeach()
target_link_libraries(darwin_io PRIVATE darwin_pcl)
darwin_forbid_caf(darwin_io)

# A real RGB-D sensor (or an .oni recording) through OpenNI2: off by
# default; its headers are seen by io/vision/openni.cpp only.
if(DARWIN_WITH_OPENNI2)
  find_path(OPENNI2_INCLUDE_DIR OpenNI.h PATH_SUFFIXES openni2)
  find_library(OPENNI2_LIBRARY OpenNI2)
  if(NOT OPENNI2_INCLUDE_DIR OR NOT OPENNI2_LIBRARY)
    message(FATAL_ERROR "DARWIN_WITH_OPENNI2=ON but OpenNI2 was not found: "
                        "apt-get install libopenni2-dev")
  endif()
  set_source_files_properties(vision/openni.cpp PROPERTIES
    COMPILE_DEFINITIONS DARWIN_WITH_OPENNI2
    COMPILE_OPTIONS "-isystem;${OPENNI2_INCLUDE_DIR}")
  target_link_libraries(darwin_io PRIVATE ${OPENNI2_LIBRARY})
  message(STATUS "OpenNI2 grabber: ${OPENNI2_LIBRARY}")
endif()

# The physics cell (io/world/cell.hpp's mujoco engine) in its own library:
# MuJoCo (libmujoco-dev) and its offscreen renderer, software OpenGL
# without a display (libosmesa6-dev, which loads LLVM), only where a world
# is simulated (the world service, the physics tests and benchmark).
find_package(mujoco REQUIRED)
find_library(OSMESA_LIBRARY NAMES OSMesa REQUIRED)
add_library(darwin_physics STATIC world/cell_model.cpp world/mujoco_cell.cpp)
darwin_public_headers(darwin_physics)
darwin_target_settings(darwin_physics)
target_link_libraries(darwin_physics PUBLIC darwin_io
                      PRIVATE mujoco::mujoco ${OSMESA_LIBRARY})
