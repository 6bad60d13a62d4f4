find_package(Catch2 2.13 REQUIRED)
include(Catch)

# One Catch2 main shared by every test program.
add_library(tcestd_catch_main OBJECT catch_main.cpp)
target_link_libraries(tcestd_catch_main PUBLIC Catch2::Catch2)

# tcestd_add_test(name SOURCES... LIBS...): one test program per module, registered with CTest.
function(tcestd_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:tcestd_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    TCESTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TCESTD_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  tcestd_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}:")
endfunction()

tcestd_add_test(test_can_signal_codec SOURCES can/test_signal_codec.cpp LIBS tcestd::can)
tcestd_add_test(test_can_dbc SOURCES can/test_dbc_statements.cpp can/test_dbc_errors.cpp
  can/test_dbc_writer.cpp can/test_dbc_tolerant.cpp can/test_dbc_real.cpp LIBS tcestd::can)
tcestd_add_test(test_can_candump_log SOURCES can/test_candump_log.cpp LIBS tcestd::can)
tcestd_add_test(test_can_asc_log SOURCES can/test_asc_log.cpp LIBS tcestd::can)
tcestd_add_test(test_can_blf_log SOURCES can/test_blf_log.cpp LIBS tcestd::can ZLIB::ZLIB)
tcestd_add_test(test_can_decimal_text SOURCES can/test_decimal_text.cpp LIBS tcestd::can)
tcestd_add_test(test_can_bus_state SOURCES can/test_bus_state.cpp LIBS tcestd::can)
tcestd_add_test(test_can_integrity SOURCES can/test_integrity.cpp LIBS tcestd::can)
tcestd_add_test(test_config
  SOURCES config/test_values.cpp config/test_files.cpp config/test_inputs.cpp
          config/test_bus_and_live.cpp config/test_estimators.cpp config/test_dbc_problems.cpp
          config/test_layers.cpp config/test_vehicle.cpp config/test_integrity.cpp
          config/test_cam_reference.cpp
  LIBS tcestd::config)
tcestd_add_test(test_daemon_engine_live SOURCES daemon/test_engine_live.cpp LIBS tcestd::daemon_core)
tcestd_add_test(test_daemon_tick_latency SOURCES daemon/test_tick_latency.cpp LIBS tcestd::daemon_core)
# The log: levels, sinks, the journal entry, the run's queue and the loop's lines; the
# allocation test counts malloc itself (daemon/src/alloc_count.cpp), so not under ASan.
tcestd_add_test(test_daemon_log SOURCES daemon/test_log.cpp daemon/test_log_queue.cpp
                LIBS tcestd::daemon_core)
target_include_directories(test_daemon_log PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src)
if(NOT TCESTD_SANITIZE)
  tcestd_add_test(test_daemon_log_alloc SOURCES daemon/test_log_alloc.cpp
                  ${PROJECT_SOURCE_DIR}/daemon/src/alloc_count.cpp LIBS tcestd::daemon_core)
  target_include_directories(test_daemon_log_alloc PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src)
endif()
# `tcestd status`: the snapshot's hand-over and replies, and the socket on the host.
tcestd_add_test(test_daemon_status SOURCES daemon/test_status_format.cpp
                daemon/test_status_server.cpp daemon/test_status_client.cpp
                LIBS tcestd::daemon_core)

# The programs the whole-program tests hand to their scripts (tests/arm64/emulated_programs.cmake:
# in a cross build, wrappers that run them under the emulator).
include(${CMAKE_CURRENT_SOURCE_DIR}/arm64/emulated_programs.cmake)
tcestd_test_program(tcestd_exe tcestd)
tcestd_test_program(tcsim_exe tcsim)
tcestd_test_program(tcsim_logdump_exe tcsim_logdump)

# Whole-program tests of the tcestd binary.
add_test(NAME golden_replay COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/golden_replay.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/cli.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# --log-level and logging.level: the level's effect, the command line's over the file's.
add_test(NAME log_level COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/log_level.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# Counters and checksums on the demo drive: frozen sender, flipped bits, dropped frames.
add_test(NAME integrity_replay COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/integrity_replay.py
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# Outputs on an integrator's DBC, read back by python3-can and python3-canmatrix.
add_test(NAME output_mapping COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/output_mapping.py
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
add_test(NAME nothing_lost COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/nothing_lost.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# Vector ASC and BLF in: python-can's conversions of the demo drive and a real car's log
# replay to the candump replay's CSV; bad lines and objects named and counted.
add_test(NAME vector_logs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/vector_logs.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# Every signal layout of the DBC corpus and the real data, tcestd dbc-dump against Debian's
# python3-canmatrix (docs/dbc.md); /usr/bin/python3 has Debian's modules.
add_test(NAME dbc_canmatrix COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dbc/compare_canmatrix.py
         ${tcestd_exe} ${PROJECT_SOURCE_DIR}/../shared/data/dbc-corpus
         ${PROJECT_SOURCE_DIR}/../shared/data/real/dbc)
add_test(NAME dbc_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dbc/cli_dbc.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
tcestd_add_test(test_estimators_ctm1_chain SOURCES estimators/test_ctm1_chain.cpp LIBS tcestd::estimators)
tcestd_add_test(test_daemon_engine SOURCES daemon/test_engine.cpp LIBS tcestd::daemon_core)
tcestd_add_test(test_relaxation_fit SOURCES daemon/test_relaxation_fit.cpp LIBS tcestd::daemon_core)
tcestd_add_test(test_held_back_validation SOURCES daemon/test_held_back_validation.cpp
                LIBS tcestd::daemon_core)
# Real-vehicle logs from ../shared/data/real (used in place).
tcestd_add_test(test_real_vehicles SOURCES real/test_real_vehicles.cpp LIBS tcestd::daemon_core)

# Estimators (Ch. 4-5): the torque models and the EKF with unknown input.
tcestd_add_test(test_torque_models SOURCES estimators/test_torque_models.cpp LIBS tcestd::estimators)
tcestd_add_test(test_transient_slip SOURCES estimators/test_transient_slip.cpp LIBS tcestd::estimators)
tcestd_add_test(test_torque_timing SOURCES estimators/test_torque_timing.cpp LIBS tcestd::estimators)
tcestd_add_test(test_converter SOURCES estimators/test_converter.cpp support/counting_new.cpp LIBS tcestd::estimators)
tcestd_add_test(test_ekf_ui SOURCES estimators/test_ekf_ui.cpp support/counting_new.cpp LIBS tcestd::estimators)
tcestd_add_test(test_ekf_ui_transient SOURCES estimators/test_ekf_ui_transient.cpp support/counting_new.cpp LIBS tcestd::estimators)
tcestd_add_test(test_ekf_ui_exponential SOURCES estimators/test_ekf_ui_exponential.cpp LIBS tcestd::estimators)
tcestd_add_test(test_touchpoint SOURCES touchpoint/test_touchpoint_adaptive.cpp
                touchpoint/test_touchpoint_backstepping.cpp touchpoint/test_touchpoint_identify.cpp
                touchpoint/test_touchpoint_lever.cpp
                touchpoint/test_touchpoint_direct.cpp touchpoint/test_touchpoint_trigger.cpp
                touchpoint/test_touchpoint_gaps.cpp
                LIBS tcestd::estimators)
tcestd_add_test(test_touchpoint_alloc SOURCES touchpoint/test_touchpoint_alloc.cpp support/counting_new.cpp LIBS tcestd::estimators)
tcestd_add_test(test_touchpoint_stage SOURCES touchpoint/test_touchpoint_stage.cpp LIBS tcestd::estimators)
tcestd_add_test(test_cam_reference SOURCES touchpoint/test_cam_reference.cpp LIBS tcestd::estimators)


# tcsim, the plant simulator.
tcestd_add_test(test_tcsim_actuator SOURCES tcsim/test_tcsim_actuator.cpp LIBS tcestd::tcsim)
tcestd_add_test(test_tcsim_vehicle SOURCES tcsim/test_tcsim_vehicle.cpp LIBS tcestd::tcsim)
tcestd_add_test(test_tcsim_scenario SOURCES tcsim/test_tcsim_scenario.cpp LIBS tcestd::tcsim)
tcestd_add_test(test_tcsim_family SOURCES tcsim/test_tcsim_family.cpp LIBS tcestd::tcsim)
tcestd_add_test(test_tcsim_homing SOURCES tcsim/test_tcsim_homing.cpp LIBS tcestd::tcsim)
# tcestd calibrate --driven both on tcsim's calibration drive (torque sensor, GNSS reference).
add_test(NAME calibrate_4wd COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/calibrate_4wd.sh
         ${tcsim_exe} ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# A calibration as a layer over the design file: the bench's, then the drive's (docs/configuration.md).
add_test(NAME calibration_layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/calibration_layers.sh
         ${tcsim_exe} ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# The vehicle family's maker data loads, decodes and replays (docs/tcsim.md "The vehicle family").
add_test(NAME tcsim_family COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tcsim/family.sh
         ${tcsim_exe} ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# calibrate --driven both with the ABS wheel speeds 30 ms late: the lag stays in the replay's
# signal chain, J_f is held, every value plausible; held-back validation and range refusals.
add_test(NAME calibrate_lag COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/calibrate_lag.sh
         ${tcsim_exe} ${tcestd_exe} ${PROJECT_SOURCE_DIR})
add_executable(tcsim_logdump tcsim/logdump.cpp)
target_link_libraries(tcsim_logdump PRIVATE tcestd::can)
tcestd_warnings(tcsim_logdump)
add_test(NAME tcsim_readback COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tcsim/readback.sh
         ${tcsim_exe} ${tcsim_logdump_exe} ${tcestd_exe} ${PROJECT_SOURCE_DIR})

# Real-kernel SocketCAN scenarios (label vm): each boots Debian's kernel under qemu with the
# build tree visible through 9p (tests/vm/vm-run). Serialised among themselves: each guest
# takes a whole host core. Not in sanitizer builds (scripts/test runs them once, plainly).
if(NOT TCESTD_SANITIZE)
  foreach(scenario equals_replay faults flood lifecycle state control unit status)
    add_test(NAME vm_${scenario}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vm/scenario ${scenario} ${PROJECT_BINARY_DIR}
                     ${PROJECT_SOURCE_DIR})
    set_tests_properties(vm_${scenario} PROPERTIES LABELS vm RESOURCE_LOCK vm TIMEOUT 600)
  endforeach()
endif()

# cmake --install into a staging root: files where Debian expects them; the unit verified.
add_test(NAME install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install.sh ${PROJECT_BINARY_DIR})
# Label native: it runs the installed binary itself, so a cross build skips it (ctest -LE).
set_tests_properties(install PROPERTIES LABELS native)
# The installed libraries used by another project; the package's version (tests/package).
add_subdirectory(package)
# Friction coefficient and the RLS adaptive table (Ch. 6); the learned-state file.
tcestd_add_test(test_friction SOURCES friction/test_friction.cpp friction/test_friction_timing.cpp
                support/counting_new.cpp LIBS tcestd::estimators)
tcestd_add_test(test_learned_state SOURCES daemon/test_learned_state_format.cpp
                daemon/test_learned_state_file.cpp daemon/test_state_store.cpp
                daemon/test_state_json.cpp LIBS tcestd::daemon_core)
if(TARGET tcsim)
  add_test(NAME state_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/state_resume.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  # tcestd state show/reset/export/import on files replay writes (docs/files.md).
  add_test(NAME state_commands COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/state_commands.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  add_test(NAME control_mode COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/control_mode.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  add_test(NAME friction_guard COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/friction_guard.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  # scripts/demo's second part: the touchpoint and the table learn and are scored.
  add_test(NAME demo_launches COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tcsim/demo_launches.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  # The touchpoint's prior on a short drive without learned state.
  add_test(NAME prior_short_drive COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/touchpoint/prior_short_drive.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  # The clutch state's open threshold that follows the touchpoint, against the fixed one.
  add_test(NAME open_threshold COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/touchpoint/open_threshold.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
  # calibrate-actuator accepts the bench of a drawn vehicle with a high reduction, and a refused
  # bench says how many runs would determine K (that many are then accepted).
  add_test(NAME family_bench COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/touchpoint/family_bench.sh
           ${tcestd_exe} ${tcsim_exe})
  # A 0.12 V cam-sensor drift flagged at the home stop on a drawn vehicle; none without it.
  add_test(NAME cam_drift_flag COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/touchpoint/cam_drift_flag.sh
           ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
endif()
add_test(NAME friction_config COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/friction_config.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})

# tools/apply-fragment writes each value at its section path, keys that occur in several
# sections included, and leaves every other line of the base as it is.
add_test(NAME apply_fragment_paths COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/tools/apply_fragment_paths.py ${PROJECT_SOURCE_DIR})
# tools/compare-truth scores a gear change's window apart from overtaken and slipping.
add_test(NAME shift_scoring COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/tools/shift_scoring.py ${PROJECT_SOURCE_DIR})
# tools/touchpoint-passages counts a hand-made truth's passages and slow loaded ticks.
add_test(NAME touchpoint_passages COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/tools/touchpoint_passages.py ${PROJECT_SOURCE_DIR})
# scoring.py's gear-change window at a realistic epoch, with gears that are not numbers.
add_test(NAME shift_window COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/tools/shift_window.py ${PROJECT_SOURCE_DIR})

# tools/report in quick mode on short drives: every table present with finite figures. It
# needs bench_pipeline (the performance table), so it exists where the benchmarks are built.
if(TCESTD_BUILD_BENCH AND NOT TCESTD_SANITIZE)
  add_test(NAME report_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/report_quick.py
           ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(report_quick PROPERTIES TIMEOUT 180)
endif()
# shift_in_progress: status bit 13 on the shift's ticks, the mu table learns nothing there.
add_test(NAME shift_gate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/shift_gate.sh
         ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
# A progressive clutch spring: the friction stage's F_N = k_c e (1 + k_c2 e).
add_test(NAME progressive_spring COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/progressive_spring.sh
         ${tcestd_exe} ${PROJECT_SOURCE_DIR})
# vehicle.converter: T_to from the converter characteristic where the bus has no torque ratio.
add_test(NAME converter_torque COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/daemon/converter_torque.sh
         ${tcestd_exe} ${tcsim_exe} ${PROJECT_SOURCE_DIR})
# tools/family-report's smoke run: one drawn vehicle through the calibration workflow.
add_test(NAME family_report_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/family_quick.sh
         ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# Label native: the tool runs the build tree's programs itself (no emulator in a cross build).
set_tests_properties(family_report_quick PROPERTIES LABELS native)

# Multiply-adds rounded twice on every architecture (-ffp-contract=off, docs/building.md).
tcestd_add_test(test_fp_contract SOURCES arm64/test_fp_contract.cpp)
# The cross build (docs/building.md, "arm64"): the bundled drive replays on arm64, under the
# emulator, to the bytes the native build's binary writes.
if(CMAKE_CROSSCOMPILING_EMULATOR)
  set(TCESTD_NATIVE_TCESTD ${PROJECT_SOURCE_DIR}/build/daemon/tcestd CACHE FILEPATH
      "The native build's tcestd, whose replay the arm64 one must match byte for byte")
  add_test(NAME arm64_replay_identity
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/arm64/replay_identity.sh ${TCESTD_NATIVE_TCESTD}
                   ${tcestd_exe} ${PROJECT_SOURCE_DIR})
  set_tests_properties(arm64_replay_identity PROPERTIES LABELS arm64)
endif()
