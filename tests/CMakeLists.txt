find_package(GTest REQUIRED)
# One folder per core module (tests/<module>/), plus gui/ and cli/ (end-to-end through the executables).
foreach(dir geometry io sensors sim calib tracking mapping inspect loop engine cli gui fuzz package plot)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
