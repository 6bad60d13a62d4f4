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
