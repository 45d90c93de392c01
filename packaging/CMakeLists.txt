# Debian package of the application (cpack -G DEB in the build folder).
install(FILES thermomap.desktop DESTINATION share/applications OPTIONAL)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME thermomap)
set(CPACK_PACKAGE_CONTACT "ThermoMap developers")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
include(CPack)
