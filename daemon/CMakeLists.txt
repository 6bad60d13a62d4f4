# The daemon: input table, tick engine, output encoding, replay; `tcestd` links them.
add_library(tcestd_daemon_core
  src/input_table.cpp
  src/output_signals.cpp
  src/output_frames.cpp
  src/output_schedule.cpp
  src/engine.cpp
  src/csv_writer.cpp
  src/log_reader.cpp
  src/calibrate.cpp
  src/calibration/drives.cpp
  src/calibration/ekf_noise_choice.cpp
  src/calibration/fitted_config.cpp
  src/calibration/four_wheel_fit.cpp
  src/calibration/relaxation_fit.cpp
  src/calibration/fragment.cpp
  src/calibration/plausibility.cpp
  src/calibration/radius_fit.cpp
  src/calibration/single_axle_fits.cpp
  src/calibration/speed_pair_fit.cpp
  src/calibration/validation.cpp
  src/calibrate_actuator.cpp
  src/output_file.cpp
  src/provenance.cpp
  src/replay.cpp
  src/learned_state.cpp
  src/learned_state_file.cpp
  src/state_store.cpp
  src/json_parser.cpp
  src/state_json_reader.cpp
  src/state_json_writer.cpp
  src/state_command.cpp
  src/state_read.cpp
  src/state_show.cpp
  src/state_export.cpp
  src/state_reset.cpp
  src/state_replace.cpp
  src/log/journal_sink.cpp
  src/log/journal_stream.cpp
  src/log/log_queue.cpp
  src/log/logger.cpp
  src/log/stderr_sink.cpp
  src/live.cpp
  src/live/channels.cpp
  src/live/loop.cpp
  src/live/loop_log.cpp
  src/live/save_schedule.cpp
  src/live/status_client.cpp
  src/live/status_format.cpp
  src/live/status_publish.cpp
  src/live/status_server.cpp
  src/live/stop_summary.cpp
  src/live/systemd_notify.cpp
  src/tick_latency.cpp)
add_library(tcestd::daemon_core ALIAS tcestd_daemon_core)
target_include_directories(tcestd_daemon_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The daemon's own parts name each other by folder ("log/log_queue.hpp").
target_include_directories(tcestd_daemon_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# SHA-256 of the logs a calibration came from (provenance.cpp): GnuTLS's nettle.
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
target_link_libraries(tcestd_daemon_core PUBLIC tcestd::config tcestd::estimators tcestd::can
                                          tcestd::can_socket fmt::fmt spdlog::spdlog
                                          Threads::Threads PRIVATE PkgConfig::LIBSYSTEMD
                                          PkgConfig::NETTLE)
# The version the learned-state file records (provenance.cpp).
target_compile_definitions(tcestd_daemon_core PRIVATE TCESTD_VERSION="${PROJECT_VERSION}")
tcestd_warnings(tcestd_daemon_core)

# The tcestd binary: main.cpp dispatches to the commands in src/cli/.
set(TCESTD_CLI_SOURCES
  src/main.cpp
  src/cli/options.cpp
  src/cli/cmd_dbc.cpp
  src/cli/cmd_check_config.cpp
  src/cli/cmd_run.cpp
  src/cli/cmd_status.cpp
  src/cli/cmd_replay.cpp
  src/cli/cmd_calibrate.cpp)
add_executable(tcestd ${TCESTD_CLI_SOURCES})
target_link_libraries(tcestd PRIVATE tcestd::daemon_core)
target_compile_definitions(tcestd PRIVATE TCESTD_VERSION="${PROJECT_VERSION}")
tcestd_warnings(tcestd)
install(TARGETS tcestd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The same daemon with every heap allocation counted (alloc_count.cpp replaces malloc), for
# the vm test that asserts the loop allocates nothing after warm-up. Not in sanitizer
# builds: ASan owns malloc there.
if(NOT TCESTD_SANITIZE)
  add_executable(tcestd-alloccount ${TCESTD_CLI_SOURCES} src/alloc_count.cpp)
  target_link_libraries(tcestd-alloccount PRIVATE tcestd::daemon_core)
  target_compile_definitions(tcestd-alloccount PRIVATE TCESTD_VERSION="${PROJECT_VERSION}")
  tcestd_warnings(tcestd-alloccount)
endif()
