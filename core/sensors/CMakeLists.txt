# core/sensors: live devices. GigE Vision cameras through Aravis 0.8 (GLib/Aravis only in the .cpp files),
# live Velodyne over UDP and libpcap, the recorder, and the test rig that serves a session over the real
# protocols (Aravis's fake GigE camera + UDP replay).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
find_package(yaml-cpp REQUIRED)
set(sensors_sources
  src/gige_camera.cpp
  src/fake_gige_camera.cpp
  src/fake_genicam.cpp
  src/lidar_stream.cpp
  src/live_lidar.cpp
  src/udp_replay.cpp
  src/recorder.cpp
  src/recover.cpp
  src/resend_relay.cpp
  src/session_server.cpp)
thermomap_add_module(sensors SOURCES ${sensors_sources} DEPS tm_io Threads::Threads
  PRIVATE_DEPS PkgConfig::ARAVIS thermomap_pcap yaml-cpp)
