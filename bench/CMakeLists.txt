# benchmarks
find_package(benchmark REQUIRED)
add_executable(tcestd_touchpoint_bench touchpoint_bench.cpp)
target_link_libraries(tcestd_touchpoint_bench PRIVATE tcestd::estimators benchmark::benchmark)
tcestd_warnings(tcestd_touchpoint_bench)
