# The man pages tcestd(1) and tcestd-COMMAND(1), made by help2man from `tcestd --help`
# (make-pages). Without help2man they are left out (TCESTD_MAN_PAGES=AUTO) or the configure
# fails (ON: the Debian package's build).
set(TCESTD_MAN_PAGES AUTO CACHE STRING "Make and install the man pages: AUTO, ON or OFF")
find_program(HELP2MAN help2man)
if(TCESTD_MAN_PAGES STREQUAL "ON" AND NOT HELP2MAN)
  message(FATAL_ERROR "TCESTD_MAN_PAGES=ON: help2man not found (apt install help2man)")
endif()
if(NOT TCESTD_MAN_PAGES STREQUAL "OFF" AND HELP2MAN)
  set(pages ${CMAKE_CURRENT_BINARY_DIR}/pages)
  add_custom_command(
    OUTPUT ${pages}/tcestd.1
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make-pages ${pages} ${PROJECT_VERSION}
            ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:tcestd>
    DEPENDS tcestd make-pages help-page tcestd.h2m files.h2m
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "man pages from tcestd --help")
  add_custom_target(tcestd_man_pages ALL DEPENDS ${pages}/tcestd.1)
  install(DIRECTORY ${pages}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING
          PATTERN "*.1" PATTERN programs EXCLUDE)
endif()
