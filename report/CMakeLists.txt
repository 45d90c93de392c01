# report/: the survey report (QTextDocument, QPdfWriter), outside core/ which has no Qt. Shared by the CLI
# (`thermomap-cli report`) and the GUI (File > Export report).
find_package(Qt5 5.15 COMPONENTS Gui REQUIRED)
find_package(nlohmann_json REQUIRED)
add_library(tm_report STATIC src/survey_views.cpp src/survey_report.cpp src/survey_data.cpp)
target_include_directories(tm_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tm_report PUBLIC tm_inspect tm_engine Qt5::Gui PRIVATE tm_mapping tm_plot nlohmann_json::nlohmann_json)
thermomap_target_defaults(tm_report)
