find_package(PCL 1.13 REQUIRED COMPONENTS common io surface)
find_package(assimp REQUIRED)

thermomap_add_test(test_mapping_colormap SOURCES test_colormap.cpp DEPS tm_mapping)

# Independent readers: PCL (PLY, PCD), assimp (OBJ, glTF); LAS is checked byte by byte against the spec.
thermomap_add_test(test_mapping_writers SOURCES test_writers.cpp DEPS tm_mapping ${PCL_LIBRARIES} assimp::assimp)
target_include_directories(test_mapping_writers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
thermomap_add_test(test_mapping_store SOURCES test_map_store.cpp DEPS tm_mapping)
# Links PCL's console only to check that meshing keeps it quiet.
thermomap_add_test(test_mapping_builder SOURCES test_map_builder.cpp DEPS tm_mapping ${PCL_LIBRARIES})
target_include_directories(test_mapping_builder SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# Maps built from simulated sessions with ground-truth poses (needs the simulator).
if(TARGET tm_sim)
  thermomap_add_test(test_mapping_sim SOURCES test_sim_map.cpp DEPS tm_mapping tm_sim TIMEOUT 600)
  # TSDF mesh + texture atlas against the simulator's ray-cast truth; files read back by assimp and libtiff.
  find_package(embree 3 REQUIRED)
  find_package(TIFF REQUIRED)
  thermomap_add_test(test_mapping_tsdf SOURCES test_tsdf_mesh.cpp
    DEPS tm_mapping tm_sim embree assimp::assimp TIFF::TIFF TIMEOUT 600)
endif()

# The export command end to end: app/cli's main + cmd_export.cpp linked alone (the full thermomap-cli also
# needs every other command's module), driven as a process on a store written by the test.
find_package(CLI11 REQUIRED)
add_executable(thermomap-cli-export-only ${CMAKE_SOURCE_DIR}/app/cli/main.cpp ${CMAKE_SOURCE_DIR}/app/cli/cmd_export.cpp)
find_package(nlohmann_json REQUIRED)
target_link_libraries(thermomap-cli-export-only PRIVATE tm_mapping tm_engine tm_buildinfo CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(thermomap-cli-export-only PRIVATE THERMOMAP_VERSION="${PROJECT_VERSION}")
thermomap_target_defaults(thermomap-cli-export-only)
thermomap_add_test(test_mapping_export_cli SOURCES test_export_cli.cpp DEPS tm_mapping ${PCL_LIBRARIES} assimp::assimp)
target_include_directories(test_mapping_export_cli SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(test_mapping_export_cli PRIVATE
  THERMOMAP_EXPORT_CLI="$<TARGET_FILE:thermomap-cli-export-only>")
add_dependencies(test_mapping_export_cli thermomap-cli-export-only)

# run -> map.tmdb -> export, with the full thermomap-cli on a short simulated session.
if(TARGET thermomap-cli)
  find_package(nlohmann_json REQUIRED)
  thermomap_add_test(test_mapping_run_cli SOURCES test_run_cli.cpp
    DEPS tm_mapping ${PCL_LIBRARIES} nlohmann_json::nlohmann_json TIMEOUT 600)
  target_include_directories(test_mapping_run_cli SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(test_mapping_run_cli PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
  add_dependencies(test_mapping_run_cli thermomap-cli)
endif()
