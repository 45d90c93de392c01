# core/buildinfo: the version, the git revision of the build and the versions of the libraries built against
# (`--version`, the About dialog). The revision header is regenerated at every build (cheap; rewritten only
# when it changes), so it follows commits without re-running CMake.
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(thermomap_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${_gen}/thermomap_git_revision.h
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${_gen}/thermomap_git_revision.h
  COMMENT "git revision of the source tree"
  VERBATIM)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS_BI REQUIRED IMPORTED_TARGET aravis-0.8)
find_package(SQLite3 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_path(BI_PCL_INCLUDE pcl/pcl_config.h PATH_SUFFIXES pcl-1.13 pcl-1.14 pcl-1.12 REQUIRED)
find_path(BI_VTK_INCLUDE vtkVersionMacros.h PATH_SUFFIXES vtk-9.1 vtk-9.2 vtk-9.3 vtk-9.0 REQUIRED)
find_path(BI_OPENCV_INCLUDE opencv2/core/version.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_path(BI_CERES_INCLUDE ceres/version.h REQUIRED)
find_path(BI_EMBREE_INCLUDE embree3/rtcore_config.h REQUIRED)

thermomap_add_module(buildinfo SOURCES src/build_info.cpp src/library_versions.cpp src/resources.cpp
  PRIVATE_DEPS PkgConfig::ARAVIS_BI SQLite::SQLite3 Eigen3::Eigen thermomap_pcap)
target_include_directories(tm_buildinfo SYSTEM PRIVATE ${BI_PCL_INCLUDE} ${BI_VTK_INCLUDE} ${BI_OPENCV_INCLUDE}
  ${BI_CERES_INCLUDE} ${BI_EMBREE_INCLUDE})
target_include_directories(tm_buildinfo PRIVATE ${_gen})
add_dependencies(tm_buildinfo thermomap_git_revision)
target_compile_definitions(tm_buildinfo PRIVATE THERMOMAP_SOURCE_RESOURCE_DIR="${CMAKE_SOURCE_DIR}/resources")
