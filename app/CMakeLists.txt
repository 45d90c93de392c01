find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# thermomap-cli: one file per command under cli/, each registering its subcommand.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(thermomap-cli ${cli_sources})
target_link_libraries(thermomap-cli PRIVATE thermomap_core_all CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(thermomap-cli PRIVATE THERMOMAP_VERSION="${PROJECT_VERSION}"
  THERMOMAP_RESOURCE_DIR="${CMAKE_SOURCE_DIR}/resources")
thermomap_target_defaults(thermomap-cli)
install(TARGETS thermomap-cli RUNTIME DESTINATION bin)

if(THERMOMAP_BUILD_GUI AND TARGET tm_gui)
  add_executable(thermomap gui/main.cpp)
  target_link_libraries(thermomap PRIVATE tm_gui)
  thermomap_target_defaults(thermomap)
  install(TARGETS thermomap RUNTIME DESTINATION bin)
endif()
