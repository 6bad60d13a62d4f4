# The packages: the libraries as another CMake or pkg-config project uses them, the man pages,
# and the one version of CMakeLists.txt and debian/changelog. The .deb itself is built, checked
# by lintian and installed into a Debian root by scripts/test (scripts/package, install.sh):
# minutes of compiling and a download, too long for this run.
add_test(NAME package_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer.sh ${PROJECT_BINARY_DIR})
add_test(NAME package_man_pages COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/man_pages.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
add_test(NAME package_version COMMAND ${PROJECT_SOURCE_DIR}/scripts/package --check-version)
set_tests_properties(package_version PROPERTIES LABELS package)
# Native: they build against or run the installed tree on this machine (a cross build skips them).
set_tests_properties(package_consumer package_man_pages PROPERTIES LABELS "package;native")
