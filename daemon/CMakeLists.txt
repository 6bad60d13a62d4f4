# The daemon: input table, tick engine, output encoding, replay; `tcestd` links them.
add_library(tcestd_daemon_core
  src/input_table.cpp
  src/output_frames.cpp
  src/engine.cpp
  src/csv_writer.cpp
  src/log_reader.cpp
  src/calibrate.cpp
  src/replay.cpp
  src/learned_state.cpp)
add_library(tcestd::daemon_core ALIAS tcestd_daemon_core)
target_include_directories(tcestd_daemon_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tcestd_daemon_core PUBLIC tcestd::config tcestd::estimators tcestd::can
                                          fmt::fmt spdlog::spdlog)
tcestd_warnings(tcestd_daemon_core)

add_executable(tcestd src/main.cpp)
target_link_libraries(tcestd PRIVATE tcestd::daemon_core)
target_compile_definitions(tcestd PRIVATE TCESTD_VERSION="${PROJECT_VERSION}")
tcestd_warnings(tcestd)
install(TARGETS tcestd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
