# tm_io: sensor files and formats. Two parts with different owners share this file; each part appends to
# the lists below in its own block, and the module is declared once at the end.
set(io_sources "")
set(io_public_deps "")
set(io_private_deps "")

# --- Velodyne packets, position packets, pcap reading (libpcap) and writing -------------------------------
find_path(PCAP_INCLUDE_DIR pcap/pcap.h REQUIRED)
find_library(PCAP_LIBRARY pcap REQUIRED)
if(NOT TARGET thermomap_pcap)
  add_library(thermomap_pcap INTERFACE)
  target_include_directories(thermomap_pcap SYSTEM INTERFACE ${PCAP_INCLUDE_DIR})
  target_link_libraries(thermomap_pcap INTERFACE ${PCAP_LIBRARY})
endif()
list(APPEND io_sources
  src/velodyne.cpp
  src/velodyne_position.cpp
  src/pcap_reader.cpp
  src/pcap_writer.cpp)
list(APPEND io_private_deps thermomap_pcap)

# --- Thermal images, FLIR FFF/SEQ, session folder, calibration YAML, ROS bags ------------------------------
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(charls REQUIRED)  # JPEG-LS raw images of FLIR .csq files (libcharls-dev)
# ROS1 bag storage from Debian (librosbag-storage-dev). Its catkin CMake config drags in ament/pluginlib
# machinery that needs Python modules Debian does not ship, so the libraries are found directly.
find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATHS /usr/include/pluginlib REQUIRED)
find_path(CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp PATHS /usr/include/class_loader REQUIRED)
find_path(RCUTILS_INCLUDE_DIR rcutils/types.h PATHS /usr/include/rcutils)
find_path(RCPPUTILS_INCLUDE_DIR rcpputils/filesystem_helper.hpp PATHS /usr/include/rcpputils)
find_path(AMENT_INDEX_CPP_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATHS /usr/include/ament_index_cpp)
find_library(ROSBAG_STORAGE_LIBRARY rosbag_storage REQUIRED)
find_library(ROSCPP_SERIALIZATION_LIBRARY roscpp_serialization REQUIRED)
find_library(ROSTIME_LIBRARY rostime REQUIRED)
find_library(CPP_COMMON_LIBRARY cpp_common REQUIRED)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
if(NOT TARGET thermomap_rosbag)
  add_library(thermomap_rosbag INTERFACE)
  target_include_directories(thermomap_rosbag SYSTEM INTERFACE ${ROSBAG_INCLUDE_DIR} ${PLUGINLIB_INCLUDE_DIR}
    ${CLASS_LOADER_INCLUDE_DIR} ${RCUTILS_INCLUDE_DIR} ${RCPPUTILS_INCLUDE_DIR} ${AMENT_INDEX_CPP_INCLUDE_DIR})
  target_link_libraries(thermomap_rosbag INTERFACE ${ROSBAG_STORAGE_LIBRARY} ${ROSCPP_SERIALIZATION_LIBRARY}
    ${ROSTIME_LIBRARY} ${CPP_COMMON_LIBRARY} ${CONSOLE_BRIDGE_LIBRARY})
endif()
list(APPEND io_sources
  src/png.cpp
  src/thermal_image.cpp
  src/flir_fff.cpp
  src/flir_file.cpp   # .fff / .seq / .csq / radiometric JPEG: one entry point
  src/calibration.cpp
  src/calibration_yaml_util.cpp
  src/tum.cpp
  src/session.cpp
  src/rosbag_reader.cpp
  src/frame_folder.cpp  # a bare pcap + folder of 16-bit frames (docs/session-format.md)
  src/kitti.cpp         # KITTI odometry folders, velodyne .bin clouds
  src/kitti_raw.cpp)    # KITTI raw drives
# tm_geometry is public: calibration.h exposes PinholeRadTan, Radiometry and SE3.
list(APPEND io_public_deps tm_geometry)
list(APPEND io_private_deps PNG::PNG TIFF::TIFF yaml-cpp thermomap_rosbag charls)
# libdeflate (already loaded with libtiff on Debian): the plain 16-bit frames decoded without zlib (png.cpp).
find_path(LIBDEFLATE_INCLUDE_DIR libdeflate.h)
find_library(LIBDEFLATE_LIBRARY deflate)
if(LIBDEFLATE_INCLUDE_DIR AND LIBDEFLATE_LIBRARY AND NOT TARGET thermomap_libdeflate)
  add_library(thermomap_libdeflate INTERFACE)
  target_include_directories(thermomap_libdeflate SYSTEM INTERFACE ${LIBDEFLATE_INCLUDE_DIR})
  target_link_libraries(thermomap_libdeflate INTERFACE ${LIBDEFLATE_LIBRARY})
  target_compile_definitions(thermomap_libdeflate INTERFACE THERMOMAP_HAVE_LIBDEFLATE)
endif()
if(TARGET thermomap_libdeflate)
  list(APPEND io_private_deps thermomap_libdeflate)
endif()

# -----------------------------------------------------------------------------------------------------------
thermomap_add_module(io SOURCES ${io_sources} DEPS ${io_public_deps} PRIVATE_DEPS ${io_private_deps})
