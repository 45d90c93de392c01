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

# -----------------------------------------------------------------------------------------------------------
thermomap_add_module(io SOURCES ${io_sources} DEPS ${io_public_deps} PRIVATE_DEPS ${io_private_deps})
