# core/engine: parameter registry, synchronous Pipeline (synchroniser + tracker + events), thread wrapper
# with bounded queues, recorded sensor sources, trajectory evaluation (evo definitions; its figure is in plot/).
find_package(yaml-cpp REQUIRED)
find_package(PNG REQUIRED)
set(engine_sources
  src/parameters.cpp
  src/pipeline.cpp
  src/run_source.cpp
  src/pipeline_params.cpp
  src/threaded_pipeline.cpp
  src/sensor_source.cpp
  src/live_source.cpp
  src/trajectory_eval.cpp
  src/mesh_params.cpp
  src/inspect_params.cpp
  src/inspection.cpp)
thermomap_add_module(engine SOURCES ${engine_sources} DEPS tm_tracking tm_inspect tm_mapping tm_sensors tm_io tm_geometry Threads::Threads
  PRIVATE_DEPS yaml-cpp PNG::PNG)
# ROS1 bags when core/io was built with its bag reader.
if(TARGET tm_io)
  get_target_property(_io_sources tm_io SOURCES)
  if(_io_sources MATCHES "rosbag_reader.cpp")
    target_compile_definitions(tm_engine PRIVATE THERMOMAP_ENGINE_HAVE_ROSBAG=1)
  endif()
endif()
