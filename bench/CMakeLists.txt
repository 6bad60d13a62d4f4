# benchmarks
find_package(benchmark REQUIRED)
# tcsim: simulated time per wall-clock time (issue 3: an hour of driving in well under a minute).
add_executable(bench_tcsim bench_tcsim.cpp)
target_link_libraries(bench_tcsim PRIVATE tcestd::tcsim benchmark::benchmark)
target_compile_definitions(bench_tcsim PRIVATE TCESTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tcestd_warnings(bench_tcsim)
