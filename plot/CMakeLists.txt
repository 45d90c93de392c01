# plot/: figures drawn with QPainter (Qt GUI only, no widgets), shared by the CLI (eval --plot), the GUI and
# the survey report. Outside core/, which has no Qt.
find_package(Qt5 5.15 COMPONENTS Gui Svg REQUIRED)
add_library(tm_plot STATIC src/axes.cpp src/trajectory_figure.cpp)
target_include_directories(tm_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tm_plot PUBLIC tm_engine Qt5::Gui PRIVATE Qt5::Svg)
thermomap_target_defaults(tm_plot)
