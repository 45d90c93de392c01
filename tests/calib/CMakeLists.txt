thermomap_add_test(test_calib_extrinsics SOURCES test_calib_extrinsics.cpp DEPS tm_calib)
thermomap_add_test(test_calib_intrinsics SOURCES test_calib_intrinsics.cpp DEPS tm_calib TIMEOUT 600)

if(TARGET tm_sim)
  # The calibration chain on the simulator's calibration-board scene (library API).
  thermomap_add_test(test_calib_sim SOURCES test_calib_sim.cpp DEPS tm_calib tm_sim)
  # The accuracy sweep over many seeds (scripts/calib-sweep.sh runs it); a tool, not a test.
  add_executable(calib_sweep calib_sweep.cpp)
  target_link_libraries(calib_sweep PRIVATE tm_calib tm_sim)
  thermomap_target_defaults(calib_sweep)
endif()

# Capture guidance (coverage, next-pose hint, missing tilt) and the edge-alignment score.
thermomap_add_test(test_calib_guidance SOURCES test_calib_guidance.cpp DEPS tm_calib)
# The guidance study: poses to fill the coverage bars, following the hint vs random (issue 15's report).
add_executable(calib_guidance_study calib_guidance_study.cpp)
target_link_libraries(calib_guidance_study PRIVATE tm_calib)
thermomap_target_defaults(calib_guidance_study)
