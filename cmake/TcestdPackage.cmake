# The CMake package and the pkg-config file of the installed libraries: find_package(tcestd)
# gives tcestd::can and tcestd::estimators (static libraries; their install rules are in
# can/ and estimators/), `pkg-config --cflags --libs tcestd` the same two for other builds.
include(CMakePackageConfigHelpers)
set(TCESTD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tcestd)
install(EXPORT tcestdTargets NAMESPACE tcestd:: DESTINATION ${TCESTD_CMAKE_DIR}
        FILE tcestdTargets.cmake)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tcestdConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/tcestdConfig.cmake
                              INSTALL_DESTINATION ${TCESTD_CMAKE_DIR})
# 0.x: a minor version may change the interface, so only the same minor version matches.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tcestdConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tcestdConfig.cmake
              ${PROJECT_BINARY_DIR}/tcestdConfigVersion.cmake DESTINATION ${TCESTD_CMAKE_DIR})
# pkg-config: the prefix found from the file's own folder, so that the file is right wherever
# the tree is installed (`cmake --install --prefix`, a staging folder).
file(RELATIVE_PATH TCESTD_PC_PREFIX /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
set(TCESTD_PC_PREFIX "\${pcfiledir}/${TCESTD_PC_PREFIX}")
set(TCESTD_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
set(TCESTD_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
foreach(dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    set(TCESTD_PC_${dir} "${CMAKE_INSTALL_${dir}}")
  endif()
endforeach()
configure_file(${PROJECT_SOURCE_DIR}/cmake/tcestd.pc.in ${PROJECT_BINARY_DIR}/tcestd.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/tcestd.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
