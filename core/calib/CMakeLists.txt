# core/calib: chessboard detection on raw thermal, intrinsics, board plane in LiDAR, extrinsics.
# OpenCV, PCL and Ceres are private: no public header includes them.
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs)
find_package(Ceres 2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common sample_consensus segmentation)

thermomap_add_module(calib
  SOURCES
    src/board.cpp
    src/chessboard.cpp
    src/intrinsics.cpp
    src/sample_selector.cpp
    src/board_lidar.cpp
    src/extrinsics.cpp
    src/session_calibration.cpp
    src/guidance.cpp
    src/edge_alignment.cpp
  DEPS tm_io tm_geometry
  PRIVATE_DEPS ${OpenCV_LIBS} Ceres::ceres ${PCL_LIBRARIES} yaml-cpp)
target_include_directories(tm_calib SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_compile_definitions(tm_calib PRIVATE ${PCL_DEFINITIONS})
