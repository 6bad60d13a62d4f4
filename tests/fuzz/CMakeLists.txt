# libFuzzer targets (configure with clang and -DTCESTD_FUZZ=ON; scripts/test does). Each runs
# as a CTest test (label fuzz) for a bounded number of iterations, starting from its corpus
# in corpus/<name>/ (kept as regression inputs); new inputs go to the build tree, never here.
add_custom_target(tcestd_fuzzers)
function(tcestd_fuzzer name runs)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_compile_definitions(fuzz_${name} PRIVATE TCESTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  tcestd_warnings(fuzz_${name})
  add_dependencies(tcestd_fuzzers fuzz_${name})
  set(found ${CMAKE_CURRENT_BINARY_DIR}/found-${name})
  add_test(NAME fuzz_${name}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   $<TARGET_FILE:fuzz_${name}> -runs=${runs} -max_total_time=120 -timeout=10
                   -rss_limit_mb=2048 -print_final_stats=1 ${found}
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  file(MAKE_DIRECTORY ${found})
endfunction()

tcestd_fuzzer(log_line 200000 tcestd::can)
tcestd_fuzzer(dbc 50000 tcestd::can)
tcestd_fuzzer(config 3000 tcestd::config)
tcestd_fuzzer(frame_decode 200000 tcestd::can)
tcestd_fuzzer(learned_state 200000 tcestd::daemon_core)
tcestd_fuzzer(state_json 100000 tcestd::daemon_core)
tcestd_fuzzer(integrity 200000 tcestd::can)
# Vector logs: seeds written by python-can (make_vector_seeds.py).
tcestd_fuzzer(asc_log 200000 tcestd::can)
tcestd_fuzzer(blf_log 20000 tcestd::can)
