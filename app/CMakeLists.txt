find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# thermomap-cli: one file per command under cli/, each registering its subcommand.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(thermomap-cli ${cli_sources})
target_link_libraries(thermomap-cli PRIVATE thermomap_core_all tm_buildinfo tm_plot tm_report CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(thermomap-cli PRIVATE THERMOMAP_VERSION="${PROJECT_VERSION}")
thermomap_target_defaults(thermomap-cli)
# Each command's unit compiles CLI11 (header-only in Debian's 2.1) and nlohmann/json into itself: 16-27 s a
# unit, mostly template instantiation that a precompiled header does not save. Compile the commands in a few
# batches instead (issue 20, the cold build). THERMOMAP_UNITY=OFF builds them one by one.
if(THERMOMAP_UNITY)
  set_target_properties(thermomap-cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 8)
endif()
install(TARGETS thermomap-cli RUNTIME DESTINATION bin)

if(THERMOMAP_BUILD_GUI AND TARGET tm_gui)
  add_executable(thermomap gui/main.cpp)
  target_link_libraries(thermomap PRIVATE tm_gui)
  thermomap_target_defaults(thermomap)
  install(TARGETS thermomap RUNTIME DESTINATION bin)
endif()

# Man pages from the programs' own --help (help2man, Debian `help2man`): build/man/*.1, installed to
# share/man/man1. The GUI's help needs no display (offscreen platform).
find_program(HELP2MAN help2man REQUIRED)
set(man_dir ${CMAKE_BINARY_DIR}/man)
add_custom_command(OUTPUT ${man_dir}/thermomap-cli.1
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:thermomap-cli> -DVERSION=${PROJECT_VERSION}
          "-DDESCRIPTION=thermal-infrared + LiDAR SLAM and 3D thermographic mapping (batch tool)"
          -DOUT=${man_dir}/thermomap-cli.1 -DSUBCOMMANDS=ON -DHELP2MAN=${HELP2MAN}
          -P ${CMAKE_SOURCE_DIR}/cmake/man_pages.cmake
  DEPENDS thermomap-cli ${CMAKE_SOURCE_DIR}/cmake/man_pages.cmake
  COMMENT "man page thermomap-cli.1 from its --help"
  VERBATIM)
set(man_pages ${man_dir}/thermomap-cli.1)
if(TARGET thermomap)
  add_custom_command(OUTPUT ${man_dir}/thermomap.1
    COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen
            ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:thermomap> -DVERSION=${PROJECT_VERSION}
            "-DDESCRIPTION=thermal-infrared + LiDAR SLAM and 3D thermographic mapping (desktop application)"
            -DOUT=${man_dir}/thermomap.1 -DHELP2MAN=${HELP2MAN} -P ${CMAKE_SOURCE_DIR}/cmake/man_pages.cmake
    DEPENDS thermomap ${CMAKE_SOURCE_DIR}/cmake/man_pages.cmake
    COMMENT "man page thermomap.1 from its --help"
    VERBATIM)
  list(APPEND man_pages ${man_dir}/thermomap.1)
endif()
# Compressed for the package (Debian policy).
set(man_gz "")
foreach(page ${man_pages})
  add_custom_command(OUTPUT ${page}.gz COMMAND gzip -9 -n -f -k ${page} DEPENDS ${page} VERBATIM)
  list(APPEND man_gz ${page}.gz)
endforeach()
add_custom_target(man_pages ALL DEPENDS ${man_pages} ${man_gz})
install(FILES ${man_gz} DESTINATION share/man/man1)
