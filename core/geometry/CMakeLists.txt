# core/geometry: Lie groups, camera model, radiometry and float image pyramids. Depends on Eigen only.
thermomap_add_module(geometry
  SOURCES
    src/so3.cpp
    src/se3.cpp
    src/camera.cpp
    src/radiometry.cpp
    src/image.cpp
  DEPS Eigen3::Eigen)

# The per-pixel loops (pyramid, gradients, radiometry) are written as plain loops for the
# auto-vectoriser; GCC 12's -O2 uses the "very cheap" cost model that skips most of them, so these
# two files get -O3 in Release (per source, nothing global).
set_source_files_properties(src/image.cpp src/radiometry.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")
