# The systemd unit template, networkd examples, and where `cmake --install` puts the daemon's
# files on a Debian system (CMAKE_INSTALL_PREFIX=/usr: GNUInstallDirs maps sysconfdir to /etc).
set(TCESTD_BIN_DIR ${CMAKE_INSTALL_FULL_BINDIR})
set(TCESTD_CONF_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/tcestd)
set(TCESTD_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
# A system install (prefix /usr) puts the unit where systemd's own pkg-config file says
# (Debian 12: /lib/systemd/system); any other prefix keeps it under the prefix.
set(unit_dir ${CMAKE_INSTALL_PREFIX}/lib/systemd/system)
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  pkg_get_variable(systemd_unit_dir systemd systemdsystemunitdir)
  if(systemd_unit_dir)
    set(unit_dir ${systemd_unit_dir})
  endif()
endif()
set(TCESTD_SYSTEMD_UNIT_DIR ${unit_dir} CACHE PATH "Where the systemd unit is installed")
configure_file(tcestd@.service.in ${CMAKE_CURRENT_BINARY_DIR}/tcestd@.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tcestd@.service DESTINATION ${TCESTD_SYSTEMD_UNIT_DIR})
install(FILES 80-tcestd-can.network 80-tcestd-vcan.netdev
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
# The example vehicle: configuration and DBC side by side (the DBC path is relative to it).
# Absolute, so that prefix /usr gives /etc/tcestd (a relative "etc" would be /usr/etc).
install(FILES ${PROJECT_SOURCE_DIR}/config/examples/example_4wd.yaml
              ${PROJECT_SOURCE_DIR}/config/examples/example_4wd.dbc
        DESTINATION ${TCESTD_CONF_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/live.md ${PROJECT_SOURCE_DIR}/docs/configuration.md
              ${PROJECT_SOURCE_DIR}/docs/files.md ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
