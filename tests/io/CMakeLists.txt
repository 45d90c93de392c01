# tests/io: one program per reader/writer family. Two owners; each keeps to its own block.

# --- Velodyne decoder, position packets, pcap reader and writer -------------------------------------------
thermomap_add_test(test_io_velodyne SOURCES test_velodyne.cpp DEPS tm_io)
thermomap_add_test(test_io_pcap SOURCES test_pcap.cpp DEPS tm_io)

# --- Thermal images, FLIR FFF/SEQ, session folder, calibration YAML, ROS bags ------------------------------
