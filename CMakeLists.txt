cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK config requires it for its MPI target.
project(ThermoMap VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Thermal-infrared + LiDAR SLAM and 3D thermographic mapping")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(THERMOMAP_PCH "Precompiled headers for the units that all parse the same Qt / Eigen headers" ON)
option(THERMOMAP_UNITY "Batch the CLI's command units and the GUI's units (unity builds)" ON)
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # ccache caches units built with a precompiled header only with this sloppiness (ccache manual,
  # "Precompiled headers"); the header's own content is still hashed.
  set(ccache_launcher ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
      ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${ccache_launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ccache_launcher})
endif()

option(THERMOMAP_BUILD_GUI "Build the Qt 5 + VTK 9 desktop application" ON)
option(THERMOMAP_BUILD_TESTS "Build the GoogleTest / QtTest suites" ON)
option(THERMOMAP_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(THERMOMAP_BUILD_FUZZ "Build libFuzzer targets (needs clang)" ON)

# Real sensor recordings live beside the project, never inside it.
set(THERMOMAP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of real sensor recordings")
get_filename_component(THERMOMAP_SHARED_DATA "${THERMOMAP_SHARED_DATA}" ABSOLUTE)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(ThermoMapTarget)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

enable_testing()
add_subdirectory(core)
add_subdirectory(plot)  # figures (QPainter): CLI, GUI, report
add_subdirectory(report)  # the survey report (QTextDocument / QPdfWriter): CLI, GUI
if(THERMOMAP_BUILD_GUI)
  add_subdirectory(gui)
endif()
add_subdirectory(app)
if(THERMOMAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(THERMOMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(packaging)
