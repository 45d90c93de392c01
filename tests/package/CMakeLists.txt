# tests/package: the Debian package, built and unpacked (dpkg -x) into a temporary root, its programs run from
# there with the source tree hidden (label `package`; skipped, with the reason, only without dpkg-deb).
add_test(NAME test_package_deb
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-with-display.sh ${CMAKE_CURRENT_SOURCE_DIR}/test_package.sh
          ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(test_package_deb PROPERTIES LABELS package TIMEOUT 600 SKIP_RETURN_CODE 77)
