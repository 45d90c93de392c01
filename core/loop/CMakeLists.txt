# core/loop: place recognition on thermal keyframes (ORB + bag of binary words written here), two-way direct
# verification with the affine brightness model, Ceres pose graph over keyframes. OpenCV and Ceres are
# private: no public header includes them.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d)
find_package(Ceres 2 REQUIRED)

thermomap_add_module(loop
  SOURCES
    src/binary_descriptor.cpp
    src/vocabulary.cpp
    src/keyframe_database.cpp
    src/thermal_orb.cpp
    src/loop_verifier.cpp
    src/pose_graph.cpp
    src/loop_closer.cpp
  DEPS tm_tracking tm_io tm_geometry
  PRIVATE_DEPS ${OpenCV_LIBS} Ceres::ceres)
target_include_directories(tm_loop SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The default vocabulary shipped in resources/ (installed next to the data; found by defaultVocabularyPath()).
target_compile_definitions(tm_loop PRIVATE
  THERMOMAP_DEFAULT_VOCABULARY="${CMAKE_SOURCE_DIR}/resources/vocabulary/thermal_orb_k10d4.tmvoc")
set_source_files_properties(src/binary_descriptor.cpp src/vocabulary.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")
