# core/mapping: colormaps, thermographic point map, meshing, map store and exporters.
# PCL and SQLite stay private: no public header names their types. PNG (frames in map.tmdb, the OBJ
# colormap strip) through tm_io's io/png.h.
find_package(nlohmann_json REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common search kdtree surface)
# meshoptimizer (decimation of the TSDF mesh) stays in src/mesh_ops.cpp.
# Embree (visibility of faces for the texture atlas) and libtiff (float atlas) are private too.
find_package(embree 3 REQUIRED)
find_package(TIFF REQUIRED)
find_package(meshoptimizer REQUIRED)

thermomap_add_module(mapping
  SOURCES
    src/colormap.cpp
    src/writers.cpp
    src/map_store.cpp
    src/map_store_writer.cpp
    src/map_builder.cpp
    src/map_builder_assign.cpp
    src/mesher.cpp
    src/tsdf.cpp
    src/tsdf_fill.cpp
    src/mesh_ops.cpp
    src/texture_atlas.cpp
    src/textured_writers.cpp
  DEPS tm_geometry tm_io
  PRIVATE_DEPS nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads ${PCL_LIBRARIES}
    meshoptimizer::meshoptimizer embree TIFF::TIFF)
target_include_directories(tm_mapping SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
