# tests/io: one program per reader/writer family. Two owners; each keeps to its own block.

# --- Velodyne decoder, position packets, pcap reader and writer -------------------------------------------
thermomap_add_test(test_io_velodyne SOURCES test_velodyne.cpp DEPS tm_io)
thermomap_add_test(test_io_pcap SOURCES test_pcap.cpp DEPS tm_io)

# --- Thermal images, FLIR FFF/SEQ, session folder, calibration YAML, ROS bags ------------------------------
find_package(PNG REQUIRED)
thermomap_add_test(test_io_thermal_image SOURCES test_thermal_image.cpp DEPS tm_io PNG::PNG)
thermomap_add_test(test_io_png SOURCES test_png.cpp DEPS tm_io PNG::PNG)
thermomap_add_test(test_io_fff SOURCES test_fff.cpp DEPS tm_io)
# .seq/.csq/radiometric JPEG; OpenCV makes the visible JPEG, ExifTool (libimage-exiftool-perl) reads back.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
thermomap_add_test(test_io_flir_file SOURCES test_flir_file.cpp DEPS tm_io opencv_core opencv_imgcodecs)
thermomap_add_test(test_io_calibration SOURCES test_calibration.cpp DEPS tm_io)
thermomap_add_test(test_io_session SOURCES test_session.cpp DEPS tm_io PNG::PNG)
# The bag is written by Debian's python3-rosbag, which only the system interpreter can import (a pyenv or
# venv python3 earlier on PATH cannot), so look in /usr/bin first.
find_program(THERMOMAP_SYSTEM_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT THERMOMAP_SYSTEM_PYTHON3)
  find_program(THERMOMAP_SYSTEM_PYTHON3 NAMES python3 REQUIRED)
endif()
thermomap_add_test(test_io_rosbag SOURCES test_rosbag.cpp DEPS tm_io)
target_compile_definitions(test_io_rosbag PRIVATE THERMOMAP_SYSTEM_PYTHON3="${THERMOMAP_SYSTEM_PYTHON3}")
# info for sessions and bags: app/cli/info_session.cpp compiled into the test (the CLI is an executable).
find_package(nlohmann_json REQUIRED)
thermomap_add_test(test_io_session_info SOURCES test_session_info.cpp ${CMAKE_SOURCE_DIR}/app/cli/info_session.cpp
  DEPS tm_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_io_session_info PRIVATE THERMOMAP_SYSTEM_PYTHON3="${THERMOMAP_SYSTEM_PYTHON3}")
