# tcestd::can — frames, signal codec, DBC reader, log formats (candump, Vector ASC and BLF),
# error-frame decoding. No I/O, no logging: tests and fuzzers link it on machines without
# kernel CAN.
add_library(tcestd_can
  src/signal_codec.cpp
  src/dbc_database.cpp
  src/dbc_parser.cpp
  src/dbc_references.cpp
  src/dbc_writer.cpp
  src/dbc_dump.cpp
  src/candump_log.cpp
  src/asc_log.cpp
  src/blf_log.cpp
  src/blf_object.cpp
  src/log_format.cpp
  src/bus_state.cpp
  src/integrity.cpp)
add_library(tcestd::can ALIAS tcestd_can)
# Boost.CRC (header-only, libboost-dev) for the CRCs of src/integrity.cpp.
find_package(Boost 1.74 REQUIRED)
# zlib (zlib1g-dev, found at the top level) inflates BLF log containers (src/blf_log.cpp).
# Boost's headers are needed to build only, zlib to link too: a consumer of the installed static
# library links it (find_dependency in cmake/tcestdConfig.cmake.in).
target_link_libraries(tcestd_can PRIVATE $<BUILD_INTERFACE:Boost::headers> ZLIB::ZLIB)
target_include_directories(tcestd_can PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tcestd_can PUBLIC cxx_std_20)
tcestd_warnings(tcestd_can)
# Installed as tcestd::can (cmake/TcestdPackage.cmake): the static library and its headers,
# all but the socket's, whose library is not installed.
set_target_properties(tcestd_can PROPERTIES EXPORT_NAME can)
install(TARGETS tcestd_can EXPORT tcestdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN socketcan.hpp EXCLUDE)

# tcestd::can_socket — the SocketCAN CAN_RAW socket and libsocketcan's controller queries:
# the only part of can/ that does I/O, kept in its own target so the pure one stays pure.
pkg_check_modules(LIBSOCKETCAN REQUIRED IMPORTED_TARGET libsocketcan)
add_library(tcestd_can_socket src/socketcan.cpp)
add_library(tcestd::can_socket ALIAS tcestd_can_socket)
target_link_libraries(tcestd_can_socket PUBLIC tcestd::can PRIVATE PkgConfig::LIBSOCKETCAN)
tcestd_warnings(tcestd_can_socket)
