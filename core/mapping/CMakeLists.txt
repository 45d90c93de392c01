# core/mapping: colormaps, thermographic point map, meshing, map store and exporters.
# PCL, Embree, SQLite and libpng stay private: no public header names their types.
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree surface)

set(_mapping_deps tm_geometry)
if(TARGET tm_io)
  list(APPEND _mapping_deps tm_io)
endif()
thermomap_add_module(mapping
  SOURCES
    src/colormap.cpp
    src/png_util.cpp
    src/writers.cpp
    src/map_store.cpp
    src/map_store_writer.cpp
    src/map_builder.cpp
    src/mesher.cpp
  DEPS ${_mapping_deps}
  PRIVATE_DEPS PNG::PNG nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads ${PCL_LIBRARIES})
target_include_directories(tm_mapping SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
if(NOT TARGET tm_io)
  # Only the header-only InputError/ThermalFrame types are used until tm_io exists.
  target_include_directories(tm_mapping PUBLIC ${CMAKE_SOURCE_DIR}/core/io/include)
endif()
