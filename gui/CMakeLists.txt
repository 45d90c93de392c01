# gui/: the Qt 5 Widgets + VTK 9 presentation layer (tm_gui). It talks to core only through core's public
# headers; VTK headers stay inside the view .cpp files so most of the GUI compiles without them.
if(NOT TARGET tm_io OR NOT TARGET tm_geometry OR NOT TARGET tm_mapping OR NOT TARGET tm_engine OR NOT TARGET tm_loop OR NOT TARGET tm_calib)
  message(STATUS "gui: tm_io / tm_geometry / tm_mapping / tm_engine / tm_loop / tm_calib not available; tm_gui and thermomap are not built")
  return()
endif()

find_package(Qt5 5.15 COMPONENTS Widgets Concurrent Charts Svg OpenGL Test REQUIRED)
find_package(VTK 9 COMPONENTS
  GUISupportQt RenderingOpenGL2 RenderingCore RenderingLOD RenderingAnnotation RenderingFreeType
  InteractionStyle CommonCore CommonDataModel CommonColor FiltersSources FiltersCore
  REQUIRED)

set(gui_sources
  src/actions.cpp
  src/anomalies_dock.cpp
  src/app_setup.cpp
  src/calib_pages.h
  src/calib_report.cpp
  src/calib_report.h
  src/calib_scatter3d.cpp
  src/calib_scatter3d.h
  src/calib_widgets.h
  src/calib_widgets.cpp
  src/calib_wizard.cpp
  src/calib_wizard_capture.cpp
  src/calib_wizard_extrinsics.cpp
  src/calib_wizard_intrinsics.cpp
  src/calib_wizard_save.cpp
  src/calib_wizard_verify.cpp
  src/calib_worker.cpp
  src/calib_worker.h
  src/connect_dialog.cpp
  src/live_controller.cpp
  src/live_ui.cpp
  src/display_cloud.cpp
  src/engine_bridge.cpp
  src/export_dialog.cpp
  src/log_dock.cpp
  src/main_window.cpp
  src/main_window_inspect.cpp
  src/main_window_anomalies.cpp
  src/map_document.cpp
  src/map_view.cpp
  src/map_view_impl.h
  src/map_view_inspect.cpp
  src/map_view_focus.cpp
  src/map_view_histogram.cpp
  src/map_view_style.h
  src/map_view_toolbar.cpp
  src/map_view_options.cpp
  src/map_pick.cpp
  src/pick_panel.cpp
  src/map_mesh_layer.cpp
  src/player_bar.cpp
  src/playback_controller.cpp
  src/preferences_dialog.cpp
  src/recent_files.cpp
  src/run_controller.cpp
  src/run_stats_dock.cpp
  src/session_document.cpp
  src/session_source.cpp
  src/session_summary_panel.cpp
  src/thermal_panel.cpp
  src/thermal_view.cpp
  src/thermal_view_tools.cpp
  src/thermal_tool_table.cpp
  src/profile_plot.cpp
  src/colour_scale_model.cpp
  src/map_view_colour.cpp
  src/main_window_colour.cpp
  ${CMAKE_SOURCE_DIR}/resources/thermomap.qrc)
file(GLOB gui_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/thermomap/gui/*.h)
list(APPEND gui_sources ${gui_headers})

add_library(tm_gui STATIC ${gui_sources})
add_library(thermomap::gui ALIAS tm_gui)
set_target_properties(tm_gui PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(tm_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tm_gui
  PUBLIC tm_engine tm_report tm_plot tm_loop tm_inspect tm_mapping tm_calib tm_io tm_geometry tm_buildinfo Qt5::Widgets Qt5::Concurrent Qt5::Charts Qt5::Svg Qt5::OpenGL
  PRIVATE ${VTK_LIBRARIES})
target_compile_definitions(tm_gui PRIVATE THERMOMAP_VERSION="${PROJECT_VERSION}")
thermomap_target_defaults(tm_gui)
vtk_module_autoinit(TARGETS tm_gui MODULES ${VTK_LIBRARIES})
# Every unit parses the same Qt Widgets and Eigen headers (about 200 k lines, half of a unit's compile time):
# parse them once (issue 20, the cold build). ccache keeps caching with the sloppiness set in the top-level
# CMakeLists. THERMOMAP_PCH=OFF builds without.
if(THERMOMAP_PCH)
  target_precompile_headers(tm_gui PRIVATE
    <QAction> <QCheckBox> <QComboBox> <QDialog> <QDoubleSpinBox> <QFileDialog> <QFileInfo> <QFormLayout>
    <QFutureWatcher> <QHBoxLayout> <QHeaderView> <QImage> <QLabel> <QLineEdit> <QMouseEvent> <QPainter>
    <QPointer> <QProgressBar> <QPushButton> <QSettings> <QSpinBox> <QString> <QTableWidget> <QTimer>
    <QVBoxLayout> <QWidget> <QtConcurrent/QtConcurrentRun>
    <Eigen/Core> <Eigen/Geometry> <algorithm> <atomic> <cmath> <functional> <map> <memory> <mutex> <string>
    <thread> <vector>)
endif()
# With the header precompiled a GUI unit still takes about 6 s, mostly instantiating the same Qt, VTK and Eigen
# templates again: batches of 8 take the target from 420 to 150 CPU-s (53 units in 7 batches; both cold, in
# one sitting; issue 20).
if(THERMOMAP_UNITY)
  set_target_properties(tm_gui PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 8)
endif()
