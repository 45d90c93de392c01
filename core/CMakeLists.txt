# The engine: one static library per module, arrows pointing only downward:
#   engine -> loop -> inspect -> mapping -> tracking -> calib -> sim -> sensors -> io -> geometry
# (buildinfo stands apart: the version, git revision and library versions for --version and About.)
# No Qt anywhere under core/.
foreach(module buildinfo geometry io sensors sim calib tracking mapping inspect loop engine)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

# Convenience target linking every core module that exists (for the CLI and benchmarks).
add_library(thermomap_core_all INTERFACE)
foreach(module geometry io sensors sim calib tracking mapping inspect loop engine buildinfo)
  if(TARGET tm_${module})
    target_link_libraries(thermomap_core_all INTERFACE tm_${module})
  endif()
endforeach()
