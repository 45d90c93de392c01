find_package(PCL 1.13 REQUIRED COMPONENTS common io)
find_package(assimp REQUIRED)

thermomap_add_test(test_mapping_colormap SOURCES test_colormap.cpp DEPS tm_mapping)

# Independent readers: PCL (PLY, PCD), assimp (OBJ, glTF); LAS is checked byte by byte against the spec.
thermomap_add_test(test_mapping_writers SOURCES test_writers.cpp DEPS tm_mapping ${PCL_LIBRARIES} assimp::assimp)
target_include_directories(test_mapping_writers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
thermomap_add_test(test_mapping_store SOURCES test_map_store.cpp DEPS tm_mapping)
thermomap_add_test(test_mapping_builder SOURCES test_map_builder.cpp DEPS tm_mapping)

# Maps built from simulated sessions with ground-truth poses (needs the simulator).
if(TARGET tm_sim)
  thermomap_add_test(test_mapping_sim SOURCES test_sim_map.cpp DEPS tm_mapping tm_sim TIMEOUT 600)
endif()
