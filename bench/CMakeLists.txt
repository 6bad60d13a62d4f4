# benchmarks
find_package(benchmark REQUIRED)

# Step cost of the torque estimators (ns per step, printed; never asserted).
add_executable(bench_torque bench_torque.cpp)
target_link_libraries(bench_torque PRIVATE tcestd::estimators benchmark::benchmark)
target_include_directories(bench_torque PRIVATE ${PROJECT_SOURCE_DIR}/tests/estimators)
tcestd_warnings(bench_torque)
add_executable(tcestd_touchpoint_bench touchpoint_bench.cpp)
target_link_libraries(tcestd_touchpoint_bench PRIVATE tcestd::estimators benchmark::benchmark)
tcestd_warnings(tcestd_touchpoint_bench)

# tcsim: simulated time per wall-clock time (the aim: an hour of driving in well under a minute).
add_executable(bench_tcsim bench_tcsim.cpp)
target_link_libraries(bench_tcsim PRIVATE tcestd::tcsim benchmark::benchmark)
target_compile_definitions(bench_tcsim PRIVATE TCESTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tcestd_warnings(bench_tcsim)

# The whole pipeline per tick on a recorded drive (tools/report's performance table): ns per
# tick, instructions per tick under callgrind (--ticks=N), heap allocations per tick after
# warm-up (--allocs, malloc counted by the daemon's alloc_count.cpp; not with sanitizers,
# which own malloc).
add_executable(bench_pipeline bench_pipeline.cpp)
if(NOT TCESTD_SANITIZE)
  target_sources(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/daemon/src/alloc_count.cpp)
endif()
target_link_libraries(bench_pipeline PRIVATE tcestd::daemon_core benchmark::benchmark)
target_compile_definitions(bench_pipeline PRIVATE TCESTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tcestd_warnings(bench_pipeline)
