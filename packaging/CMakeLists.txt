# The Debian package: `make package` (cpack -G DEB in the build folder) -> thermomap_<version>_amd64.deb.
# Binaries in /usr/bin, resources in /usr/share/thermomap/resources (found from the programs' own prefix,
# core/buildinfo/resources.h), the desktop entry, the SVG icon (hicolor), AppStream metainfo, a MIME type for
# map.tmdb, man pages, and Depends from dpkg-shlibdeps.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/resources/scenes ${CMAKE_SOURCE_DIR}/resources/vocabulary
        DESTINATION share/thermomap/resources)
install(FILES thermomap.desktop DESTINATION share/applications)
install(FILES ${CMAKE_SOURCE_DIR}/icons/thermomap.svg DESTINATION share/icons/hicolor/scalable/apps)
install(FILES thermomap.metainfo.xml DESTINATION share/metainfo RENAME org.thermomap.ThermoMap.metainfo.xml)
install(FILES thermomap-mime.xml DESTINATION share/mime/packages RENAME thermomap.xml)
# Debian policy documents: copyright and a changelog, compressed.
set(_doc ${CMAKE_BINARY_DIR}/package-doc)
file(MAKE_DIRECTORY ${_doc})
string(TIMESTAMP _date "%a, %d %b %Y %H:%M:%S +0000" UTC)
file(WRITE ${_doc}/changelog
  "thermomap (${PROJECT_VERSION}) unstable; urgency=medium\n\n  * Built from the ThermoMap source tree.\n\n -- ThermoMap developers <thermomap@example.org>  ${_date}\n")
add_custom_command(OUTPUT ${_doc}/changelog.gz
  COMMAND gzip -9 -n -f -k ${_doc}/changelog
  DEPENDS ${_doc}/changelog VERBATIM)
add_custom_target(package_doc ALL DEPENDS ${_doc}/changelog.gz)
install(FILES ${_doc}/changelog.gz copyright DESTINATION share/doc/thermomap)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME thermomap)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "ThermoMap developers")
set(CPACK_PACKAGE_CONTACT "ThermoMap developers <thermomap@example.org>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "thermal-infrared + LiDAR SLAM and 3D thermographic mapping")
# The extended description (the summary above is its first line); lines under 80 columns.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "ThermoMap calibrates a thermal camera and Velodyne LiDAR rig, tracks its motion
directly on the raw thermal counts with the LiDAR's sparse depth, closes loops,
builds a temperature-coloured 3D map, and exports clouds, meshes and tracks.
It works live (GigE Vision camera, Velodyne UDP) and on recordings: session
folders, pcap captures, ROS1 bags, FLIR SEQ, CSQ, FFF and radiometric JPEG.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "https://example.org/thermomap")
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_PACKAGE_DIRECTORY ${CMAKE_BINARY_DIR}/package)
include(CPack)
