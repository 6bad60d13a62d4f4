# tcestd::can — frames, signal codec, DBC reader, candump log format. No I/O, no logging.
add_library(tcestd_can
  src/signal_codec.cpp
  src/dbc.cpp
  src/candump_log.cpp)
add_library(tcestd::can ALIAS tcestd_can)
target_include_directories(tcestd_can PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(tcestd_can PUBLIC cxx_std_20)
tcestd_warnings(tcestd_can)
